// The critical frequency as measured quantities (SPEC section 4): P(total | f) of a cell over
// packings (seeds), fitted by the onset model (sweeps/onset.hpp) to P0, P_max, the onset f_on and
// f_crit(level), each with its interval; f_crit's class (0, finite, infinite) stated only where
// the runs decide it, else "undetermined" with what would decide it; and the adaptive search that
// spends each next block of seeds where the quantity the sweep targets is decided
// (docs/statistics.md). Pure logic over runs, so it is tested on synthetic cells.
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "sweeps/binomial.hpp"
#include "sweeps/onset.hpp"

namespace hopperflow::sweeps {

// The quantity whose interval ends a cell's search.
enum class Target { f_on, f_crit, p_max };
const char* to_string(Target t);

struct StatisticalSettings {
  int replicates = 8;       // seeds per probed frequency (replicate r uses seed base + r)
  double level = 0.5;       // the P(total) that defines f_crit
  double confidence = 0.9;  // of every interval, and of a class to be stated
  Target target = Target::f_on;
  double ci_width = 20.0;  // Hz: target f_on or f_crit stops once its interval is this narrow
  double p_width = 0.3;    // target P_max stops once its interval is this narrow
  int max_runs = 64;       // budget of runs per cell, the first 2 x replicates at 0 and f_max
};

// Runs of a cell at one frequency: n that count (unstable ones excluded), k of them total.
struct FrequencyCount {
  double f = 0.0;  // Hz
  int n = 0;
  int k = 0;
};

// Runs per frequency (unstable ones left out).
std::vector<FrequencyCount> counts_of(const std::vector<RunOutcome>& runs);

inline constexpr double kMonotonicAlpha = 0.01;  // the monotonicity test's level
inline constexpr double kFitAlpha = 0.01;        // the goodness-of-fit test's level

// P-value of the likelihood-ratio test of "P(total | f) is non-decreasing in f" against free
// per-frequency probabilities (isotonic fit by pool-adjacent-violators; the null distribution by
// a parametric bootstrap from the isotonic fit, 999 draws, fixed seed: deterministic).
double monotonicity_p_value(const std::vector<FrequencyCount>& data);

// The result of a cell's statistical search.
struct StatisticalResult {
  enum Kind {
    zero,          // f_crit = 0: P0 reaches the level (decided)
    finite,        // 0 <= f_crit <= f_max (decided)
    infinite,      // P(total | f_max) below the level (decided)
    undetermined,  // no class has the confidence asked
    no_data        // every run unstable
  } kind = finite;
  // f_crit on the line kFcritZero < [0, f_max] < kFcritInfinite.
  Estimate p0, p_max, f_on, f_crit;
  double p_zero = 0.0, p_finite = 0.0, p_infinite = 0.0;  // posterior of f_crit's class
  double p_effect = 0.0;    // posterior probability that vibration raises P by kEffect or more
  double rho = 0.0;         // share of threshold-like packings (posterior mean)
  double confidence = 0.9;  // of the intervals and of the class
  // f_on's median lies in an unprobed gap wider than the tolerance: not an estimate.
  std::optional<std::pair<double, double>> onset_gap;
  std::string decide;            // what would decide the class or the onset ("" when decided)
  int runs = 0;                  // runs that count
  int unstable = 0;              // runs excluded because they ended unstable
  double fit_p = 1.0;            // goodness of fit (goodness_of_fit_p)
  bool misfit = false;           // fit_p < kFitAlpha
  bool non_monotonic = false;    // the monotonicity test rejects at kMonotonicAlpha
  double monotonic_p = 1.0;      // its p-value
  std::optional<double> slow_f;  // lowest f whose total runs are "significantly slower" (c)
  std::vector<CurvePointP> curve;
  // f_crit's class: "62 [55–71]", "0 (P0 0.94 [0.81–0.99])", "∞(150) (P_max 0.06 [0–0.19])",
  // "undetermined (0 at P 0.55): 16 more seeds at 0 Hz", plus flags.
  std::string text(double f_max) const;
  // The curve: "P0 0.00 [0.00–0.12] · on 22 [14–31] Hz · P_max 0.70 [0.55–0.83]".
  std::string onset_text(double f_max) const;
};

// The kind as stored: zero | estimate | infinite | undetermined | no_data.
const char* to_string(StatisticalResult::Kind k);

// The adaptive search of one cell. Rounds: first f = 0 and f_max with `replicates` seeds each;
// then, while the target's interval is wider than asked (or an unprobed gap wider than the step
// lies inside it) and the budget allows, the next block where the target is decided
// (docs/statistics.md, "The search"). A frequency probed for the first time uses replicates
// 0..R-1 (the same packings as every other frequency: common random numbers); probed again, the
// next block R..2R-1, and so on. Deterministic: the same answers give the same requests,
// whatever order they arrive in.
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
  // The frequency of the next block, none when the target is decided.
  std::optional<double> next_frequency(const OnsetFit& fit) const;
  StatisticalSettings s_;
  double f_max_, step_, slow_factor_;
  OnsetModel model_;
  std::vector<RunOutcome> answers_;
  int requested_ = 0;
  int outstanding_ = 0;
  bool started_ = false, done_ = false;
};

// The result of a set of runs, however they were chosen (the search's own result, the upgrade of
// a database, the validation on blocks of a dense grid): the onset model fitted, classes
// decided at the settings' confidence, flags.
StatisticalResult evaluate_runs(const std::vector<RunOutcome>& runs, const StatisticalSettings& s,
                                double f_max, double step, double slow_factor = 1.5);

// Width of the interval [lo, hi] within [0, f_max], Hz.
double clipped_width(double lo, double hi, double f_max);

// The largest number of runs a cell can take (for progress estimates).
int max_runs_of(const StatisticalSettings& s);

}  // namespace hopperflow::sweeps
