// Which vibration variable P(total) depends on: a shape-free test of collapse. Runs at several
// amplitudes A and frequencies f are put on one axis x = a ln A + b ln(2 pi f) (b/a = 0: the
// displacement A; 1: the surface speed v = A w; 2: the intensity Gamma = A w^2 / g; a = 0: the
// frequency alone, i.e. the cycles in a fixed window), and P(total | x) is fitted as any
// non-decreasing function (isotonic regression, so plateaus and jumps are allowed). A variable
// collapses the data if this one curve predicts runs held out as well as a curve of f for each
// amplitude apart does: the score is the cross-validated log loss with whole seeds (packings) held
// out, and its standard error over them (results/REPRODUCTION.md, section 11).
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace hopperflow::sweeps {

// One vibrated run.
struct Trial {
  double A = 0.0;  // amplitude, m
  double f = 0.0;  // frequency, Hz (> 0)
  int seed = 0;    // the replicate: runs of one seed at one amplitude share their packing
  bool total = false;
};

// A non-decreasing step fit of 0/1 outcomes against x (pool adjacent violators, ties pooled).
// Each level is shrunk as (k + 1/2) / (n + 1), so no prediction is 0 or 1.
struct IsotonicFit {
  std::vector<double> x;  // distinct x, increasing
  std::vector<double> p;  // fitted P there, non-decreasing
  std::vector<int> n;     // trials at each x
  // P at any x: linear between the fitted points, the end values beyond them.
  double at(double x) const;
};
IsotonicFit isotonic(std::vector<std::pair<double, bool>> points);

// The axis a trial lands on: a ln A + b ln(2 pi f). Named as the tables name it.
struct CollapseVariable {
  std::string name;
  double a = 1.0, b = 1.0;
  double of(const Trial& t) const;
};
// The four readings of issue 45: displacement A (H1), Gamma (H2), v (H3), f alone (H4: at a fixed
// window, cycles).
std::vector<CollapseVariable> collapse_variables();

struct CollapseScore {
  int trials = 0;
  double loss = 0.0;      // mean held-out log loss, nats per run
  double delta = 0.0;     // loss minus the reference's (each amplitude its own curve in f)
  double delta_se = 0.0;  // standard error of delta over the held-out seeds
};

// Leave-one-seed-out: for each seed, fit on the other seeds' runs (at every amplitude) and score
// the seed's runs. `variable` empty: the reference, an isotonic curve in f per amplitude.
CollapseScore cross_validated(const std::vector<Trial>& trials,
                              const std::optional<CollapseVariable>& variable);

// The Kaplan-Meier estimate of a survival function from durations, each observed (the event
// happened then) or censored (it had not by then). Pointwise band from Greenwood's variance on
// the log(-log S) scale.
struct SurvivalCurve {
  std::vector<double> t;       // event times, increasing
  std::vector<double> s;       // S just after each
  std::vector<double> lo, hi;  // band
  int at_risk = 0;             // durations in all
  int events = 0;
  std::optional<double> median;  // first t with S <= 1/2; none if S stays above
};
SurvivalCurve kaplan_meier(const std::vector<std::pair<double, bool>>& durations,
                           double confidence = 0.9);

// The median of the durations' Kaplan-Meier curve with its interval, where the band's edges cross
// 1/2: "0.012 [0.008–0.020]" (s, 3 decimals); "–" without a median (S stays above 1/2), "…" for an
// upper end the band does not reach within the runs.
std::string km_median_text(const std::vector<std::pair<double, bool>>& durations,
                           double confidence = 0.9);

}  // namespace hopperflow::sweeps
