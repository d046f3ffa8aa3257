// f_crit as a measured quantity (SPEC section 4): P(total | f) of a cell over packings (seeds),
// fitted as a logistic curve in f by a Bayesian posterior on a grid, f_crit = the frequency where
// P reaches a level, with a credible interval; and the adaptive search that picks each next
// frequency where its replicates are expected to narrow that interval most (docs/statistics.md).
// Pure logic over counts of runs, so it is tested on synthetic cells with a known P(f).
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace hopperflow::sweeps {

struct StatisticalSettings {
  int replicates = 8;       // seeds per probed frequency (replicate r uses seed base + r)
  double level = 0.5;       // the P(total) that defines f_crit
  double confidence = 0.9;  // of the interval of f_crit
  double ci_width = 20.0;   // Hz: a cell stops once its interval (within [0, f_max]) is this narrow
  int max_runs = 64;        // budget of runs per cell, the first 2 x replicates at 0 and f_max
};

// P(total) of a cell from k total runs of n: k / n and its exact (Clopper-Pearson) central
// interval of the given confidence; every bound NaN when n = 0.
struct BinomialEstimate {
  double p = 0.0, lo = 0.0, hi = 0.0;
};
BinomialEstimate clopper_pearson(int k, int n, double confidence);

// Runs of a cell at one frequency: n that count (unstable ones excluded), k of them total.
struct FrequencyCount {
  double f = 0.0;  // Hz
  int n = 0;
  int k = 0;
};

// One point of the fitted curve: posterior median of P(total | f) and its central band.
struct CurvePointP {
  double f = 0.0;  // Hz
  double p = 0.0, lo = 0.0, hi = 0.0;
};

// Posterior of the logistic model P(total | f) = 1 / (1 + exp(-(f - f_c) / s)) on a grid of
// (f_c, log s) with a flat prior: f_c in [-f_max/2, 3 f_max/2] (so that "flows at 0" and "does
// not flow at f_max" are inside the model), s log-uniform in [f_max/300, f_max/2].
class LogisticPosterior {
 public:
  LogisticPosterior(double f_max, double level);
  // The binomial log-likelihood of the counts, divided by `design_effect` (>= 1): runs that
  // share a packing carry less information than independent ones (Kish's design effect).
  void set_data(const std::vector<FrequencyCount>& data, double design_effect = 1.0);

  struct Interval {
    double median = 0.0, lo = 0.0, hi = 0.0;
  };
  // f_crit = f_c + s logit(level): median and central `confidence` interval, Hz (unclipped).
  Interval fcrit(double confidence) const;
  // P(total | f): median and central band.
  Interval probability(double f, double confidence) const;
  // Expected width of the f_crit interval, clipped to [0, f_max], after n more runs at f.
  double expected_width(double f, int n, double confidence) const;

 private:
  struct Node {
    double f_c, s, f_crit;
  };
  Interval quantiles(const std::vector<double>& weight, double confidence) const;
  double f_max_;
  double design_effect_ = 1.0;
  std::vector<Node> nodes_;         // sorted by f_crit
  std::vector<double> log_weight_;  // log posterior (unnormalised), per node
  std::vector<double> weight_;      // posterior, normalised
};

// The result of a cell's statistical search.
struct StatisticalResult {
  enum Kind {
    zero,
    finite,
    infinite,
    no_data
  } kind = finite;                            // finite: 0 < f_crit <= f_max;
                                              // no_data: every run unstable
  double estimate = 0.0, lo = 0.0, hi = 0.0;  // f_crit median and interval, Hz (unclipped)
  // kind zero: P(total | 0); kind infinite: P(total | f_max); median and interval.
  double p_edge = 0.0, p_edge_lo = 0.0, p_edge_hi = 0.0;
  int runs = 0;                  // runs that count
  int unstable = 0;              // runs excluded because they ended unstable
  double design_effect = 1.0;    // the likelihood's divisor for runs that share packings
  bool non_monotonic = false;    // the monotonicity test rejects at kMonotonicAlpha
  double monotonic_p = 1.0;      // its p-value
  std::optional<double> slow_f;  // lowest f whose total runs are "significantly slower" (c)
  std::vector<CurvePointP> curve;
  // "62 [55–71]", "0 (P 0.94 [0.81–0.99])", "∞(150) (P 0.06 [0.01–0.19])", plus flags.
  std::string text(double f_max) const;
};

// The kind as stored: zero | estimate | infinite | no_data.
const char* to_string(StatisticalResult::Kind k);

inline constexpr double kMonotonicAlpha = 0.01;

// P-value of the likelihood-ratio test of "P(total | f) is non-decreasing in f" against free
// per-frequency probabilities (isotonic fit by pool-adjacent-violators; the null distribution by
// a parametric bootstrap from the isotonic fit, 999 draws, fixed seed: deterministic).
double monotonicity_p_value(const std::vector<FrequencyCount>& data);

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

// Runs per frequency (unstable ones left out).
std::vector<FrequencyCount> counts_of(const std::vector<RunOutcome>& runs);

// The posterior of a cell's runs. Runs of one replicate share its packing, so they are not
// independent: the intra-replicate correlation rho of the deviations y - mean(y at f), pooled
// over the replicates, gives Kish's design effect 1 + (m - 1) rho for clusters of mean size m,
// and the likelihood is divided by it (an interval as wide as the packings allow, however many
// frequencies share them).
LogisticPosterior fit_runs(const std::vector<RunOutcome>& runs, double f_max, double level,
                           double* design_effect = nullptr);

// The adaptive search of one cell. Rounds: first f = 0 and f_max with `replicates` seeds each;
// then, while the interval is wider than ci_width and the budget allows, the frequency of the
// grid {0, step, 2 step, ..., f_max} whose next block of replicates minimises the expected width.
// A frequency probed for the first time uses replicates 0..R-1 (the same packings as every
// other frequency: common random numbers); probed again, the next block R..2R-1, and so on.
// Deterministic: the same answers give the same requests, whatever order they arrive in.
class StatisticalSearch {
 public:
  // step: the frequency grid (Hz); slow_factor: the "c" flag of Table 4 (FcritSettings).
  StatisticalSearch(const StatisticalSettings& s, double f_max, double step,
                    double slow_factor = 1.5);
  // The requests of the next round; empty once the search is over. Call again only after
  // every request of the round has been answered with add().
  std::vector<RunRequest> next();
  void add(const RunRequest& r, bool total, bool unstable,
           std::optional<double> t90_after_vib = {});
  bool done() const { return done_; }
  int runs_requested() const { return requested_; }
  StatisticalResult result() const;
  std::vector<FrequencyCount> counts() const { return counts_of(answers_); }

 private:
  using Answer = RunOutcome;
  StatisticalSettings s_;
  double f_max_, step_, slow_factor_;
  std::vector<Answer> answers_;
  int requested_ = 0;
  int outstanding_ = 0;
  bool started_ = false, done_ = false;
};

// Width of the interval [lo, hi] within [0, f_max], Hz: what `ci_width` is compared with.
double clipped_width(double lo, double hi, double f_max);

// The largest number of runs a cell can take (for progress estimates).
int max_runs_of(const StatisticalSettings& s);

}  // namespace hopperflow::sweeps
