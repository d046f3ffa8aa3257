// The model of a cell's P(total | f) that the statistical method fits (SPEC section 4,
// docs/statistics.md "The onset model"): P(total | 0) = P0, and for f > 0
//
//     P(f) = P0 + (P_max - P0) / (1 + exp(-(f - f_on) / w)),   0 <= P0 <= P_max <= 1,
//
// so the curve starts at P0, jumps (small w) or rises (large w) around the onset f_on, and levels
// off at the plateau P_max anywhere in [P0, 1]. Runs of one packing (one replicate seed at several
// frequencies) are dependent: a packing is, with probability rho, "threshold-like" (one latent
// uniform U decides every frequency: total exactly where P(f) > U) and otherwise decides each
// frequency afresh; the mixture of the comonotone and the independence copula (Nelsen 2006,
// section 2.5). rho is a parameter of the fit, not a correction.
//
// The posterior is computed on a grid (flat priors: (P0, P_max) uniform on the triangle, f_on
// uniform in [0, f_max], w log-uniform in [f_max/300, f_max/4], rho uniform in [0, 1]); every
// interval is central and equal-tailed, interpolated within the grid's bins.
#pragma once

#include <cmath>
#include <limits>
#include <optional>
#include <vector>

namespace hopperflow::sweeps {

// A run the search asks for: frequency and replicate (seed = base seed + replicate).
struct RunRequest {
  double f = 0.0;
  int replicate = 0;
  bool operator==(const RunRequest&) const = default;
};

// A finished run as the fit sees it.
struct RunOutcome {
  RunRequest request;
  bool total = false, unstable = false;  // unstable runs do not count
  std::optional<double> t90;             // s after vibration started, total runs
};

// The logistic function 1 / (1 + exp(-z)), without overflow.
inline double logistic(double z) {
  return z >= 0 ? 1.0 / (1.0 + std::exp(-z)) : std::exp(z) / (1.0 + std::exp(z));
}

// A median and its central interval.
struct Estimate {
  double median = std::numeric_limits<double>::quiet_NaN();
  double lo = std::numeric_limits<double>::quiet_NaN();
  double hi = std::numeric_limits<double>::quiet_NaN();
};

// f_crit values on one line: kFcritZero (flows unvibrated) < any f in [0, f_max] (vibration at f
// reaches the level) < kFcritInfinite (not reached by f_max).
inline constexpr double kFcritZero = -1.0;
inline constexpr double kFcritInfinite = std::numeric_limits<double>::infinity();

// The plateau counts as above the start (an effect of vibration, so that f_on means something)
// when P_max - P0 is at least this.
inline constexpr double kEffect = 0.1;

// One point of the fitted curve: posterior median of P(total | f) and its central band.
struct CurvePointP {
  double f = 0.0;  // Hz
  double p = 0.0, lo = 0.0, hi = 0.0;
};

struct OnsetFit {
  Estimate p0, p_max, f_on, f_crit;
  double p_zero = 0.0, p_finite = 0.0, p_infinite = 0.0;  // posterior of f_crit's class
  double p_effect = 0.0;  // posterior probability of P_max - P0 >= kEffect
  double rho = 0.0;       // posterior mean of the share of threshold-like packings
  // Posterior mean of P(total | f) at each probed frequency (ascending).
  std::vector<double> probed_f, mean_p;
  std::vector<CurvePointP> curve;  // when asked for
};

struct Packings;  // the runs grouped by packing (onset.cpp)

class OnsetModel {
 public:
  // Grid resolution: nodes of P0 and P_max, of f_on, of log w, of rho. f_on's spacing is a
  // quarter of the search's step, so that a jump between two probes a step apart can sit
  // anywhere between them (for_step).
  struct Grid {
    int p = 21, f_on = 121, w = 6, rho = 3;
    static Grid for_step(double f_max, double step);
  };
  OnsetModel(double f_max, double level, double confidence, Grid grid);
  OnsetModel(double f_max, double level, double confidence)
      : OnsetModel(f_max, level, confidence, Grid{}) {}

  // The posterior of the runs (unstable ones left out); with curve_points > 0 also the posterior
  // median of P(total | f) and its band at that many frequencies evenly over [0, f_max].
  // Deterministic: the runs' order does not matter.
  OnsetFit fit(const std::vector<RunOutcome>& runs, int curve_points = 0) const;

  double f_max() const { return f_max_; }
  double level() const { return level_; }
  double confidence() const { return confidence_; }

 private:
  struct Node {  // a curve of the grid
    // p_max: the asymptote; p_end = P(f_max), the plateau as reported; f_half where P reaches
    // (P0 + p_end) / 2, the onset as reported.
    float p0, p_max, f_on, w, f_crit, p_end, f_half;
    unsigned short i0;  // grid index of p0
  };
  // The log posterior of every (node, rho) pair, rho fastest.
  std::vector<double> log_posterior(const Packings& data) const;
  double p_at(const Node& n, double f) const;
  // The posterior median of P(total | f) and its band at `points` frequencies over [0, f_max],
  // from the posterior weight of every node.
  std::vector<CurvePointP> band_curve(const std::vector<double>& weight, int points) const;

  double f_max_, level_, confidence_;
  Grid grid_;
  std::vector<double> p_values_, f_on_values_, rho_values_;
  std::vector<Node> nodes_;
};

// P-value of the fit against the runs: the deviance of the per-frequency counts from the fitted
// curve, against its distribution in 999 sets of runs drawn from the fit (same packings and
// frequencies, the fitted dependence; fixed seed, so deterministic).
double goodness_of_fit_p(const OnsetFit& fit, const std::vector<RunOutcome>& runs);

}  // namespace hopperflow::sweeps
