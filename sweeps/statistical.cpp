#include "sweeps/statistical.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <numeric>
#include <stdexcept>

#include "common/median.hpp"
#include "dem/random.hpp"

namespace hopperflow::sweeps {

namespace {

std::string number(double v, double f_max) {
  char buf[32];
  std::snprintf(buf, sizeof buf, f_max >= 20 ? "%.0f" : "%.1f", v);
  return buf;
}

std::string prob(double p) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "%.2f", p);
  return buf;
}

std::string prob_interval(const Estimate& e) {
  return prob(e.median) + " [" + prob(e.lo) + "\u2013" + prob(e.hi) + "]";
}

// A frequency on f_crit's line: kFcritZero as 0, infinity as f_max with a "+".
std::string fcrit_bound(double v, double f_max) {
  if (v == kFcritZero) return "0";
  if (std::isinf(v)) return number(f_max, f_max) + "+";
  return number(v, f_max);
}

// z with P(Z > z) = tail for a standard normal Z, by bisection on erfc.
double normal_upper(double tail) {
  double lo = 0.0, hi = 10.0;
  for (int i = 0; i < 100; ++i) {
    const double mid = 0.5 * (lo + hi);
    (0.5 * std::erfc(mid / std::sqrt(2.0)) > tail ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

// How many more seeds at a frequency with k total of n would put its P clear of the level at the
// confidence (normal approximation at the observed rate), in blocks of `replicates`; "" when no
// number of seeds would (the rate is at the level).
std::string more_seeds(int k, int n, double level, double confidence, int replicates, double f,
                       double f_max) {
  const double p = (k + 0.5) / (n + 1.0);
  const std::string at = " at " + number(f, f_max) + " Hz";
  if (std::abs(p - level) < 0.02)
    return "P" + at + " is at the level (" + std::to_string(k) + "/" + std::to_string(n) + ")";
  const double z = normal_upper(0.5 * (1.0 - confidence));
  const double needed = std::ceil(z * z * p * (1.0 - p) / ((p - level) * (p - level)));
  int more = std::max(replicates, static_cast<int>(needed) - n);
  more = (more + replicates - 1) / replicates * replicates;
  if (more > 8 * std::max(n, replicates))  // no budget of runs would: say what it is
    return "P" + at + " is near the level (" + std::to_string(k) + "/" + std::to_string(n) + ")";
  return std::to_string(more) + " more seeds" + at;
}

// Probed frequencies (every requested run, counted or not), ascending and unique.
std::vector<double> probed_of(const std::vector<RunOutcome>& runs, bool counted_only) {
  std::vector<double> f;
  for (const RunOutcome& r : runs)
    if (!counted_only || !r.unstable) f.push_back(r.request.f);
  std::sort(f.begin(), f.end());
  f.erase(std::unique(f.begin(), f.end()), f.end());
  return f;
}

// The widest part of [lo, hi] inside a gap between probed frequencies wider than `step`: its
// gap (a, b) and the overlap's middle; none if every gap there is at most `step`.
struct Gap {
  double a = 0.0, b = 0.0, middle = 0.0, overlap = 0.0;
};
std::optional<Gap> widest_gap(const std::vector<double>& probed, double lo, double hi,
                              double step) {
  std::optional<Gap> best;
  for (std::size_t i = 1; i < probed.size(); ++i) {
    const double a = probed[i - 1], b = probed[i];
    if (b - a <= step + 1e-9) continue;
    const double from = std::max(a, lo), to = std::min(b, hi);
    if (to < from) continue;
    if (!best || to - from > best->overlap) best = Gap{a, b, 0.5 * (from + to), to - from};
  }
  return best;
}

double finite_part(double v, double f_max) {
  return v == kFcritZero ? 0.0 : std::min(v, f_max);
}

}  // namespace

const char* to_string(Target t) {
  switch (t) {
    case Target::f_on:
      return "f_on";
    case Target::f_crit:
      return "f_crit";
    case Target::p_max:
      return "P_max";
  }
  return "?";
}

double monotonicity_p_value(const std::vector<FrequencyCount>& data_in) {
  std::vector<FrequencyCount> data;
  for (const FrequencyCount& c : data_in)
    if (c.n > 0) data.push_back(c);
  std::sort(data.begin(), data.end(), [](const auto& a, const auto& b) { return a.f < b.f; });
  if (data.size() < 2) return 1.0;
  // Pool-adjacent-violators: the non-decreasing fit of k/n weighted by n.
  auto isotonic = [](const std::vector<int>& n, const std::vector<int>& k) {
    std::vector<double> value, weight;
    std::vector<int> size;
    for (std::size_t i = 0; i < n.size(); ++i) {
      value.push_back(static_cast<double>(k[i]) / n[i]);
      weight.push_back(n[i]);
      size.push_back(1);
      while (value.size() > 1 && value[value.size() - 2] > value.back()) {
        const std::size_t b = value.size() - 1;
        value[b - 1] =
            (value[b - 1] * weight[b - 1] + value[b] * weight[b]) / (weight[b - 1] + weight[b]);
        weight[b - 1] += weight[b];
        size[b - 1] += size[b];
        value.pop_back(), weight.pop_back(), size.pop_back();
      }
    }
    std::vector<double> fit;
    for (std::size_t b = 0; b < value.size(); ++b)
      fit.insert(fit.end(), static_cast<std::size_t>(size[b]), value[b]);
    return fit;
  };
  auto term = [](double k, double p_hat, double q) {
    return k > 0 ? k * std::log(p_hat / q) : 0.0;
  };
  auto statistic = [&](const std::vector<int>& n, const std::vector<int>& k) {
    const std::vector<double> q = isotonic(n, k);
    double g = 0.0;
    for (std::size_t i = 0; i < n.size(); ++i) {
      const double p_hat = static_cast<double>(k[i]) / n[i];
      g += term(k[i], p_hat, q[i]) + term(n[i] - k[i], 1.0 - p_hat, 1.0 - q[i]);
    }
    return 2.0 * g;
  };
  std::vector<int> n, k;
  for (const FrequencyCount& c : data) n.push_back(c.n), k.push_back(c.k);
  const double g = statistic(n, k);
  if (g <= 1e-12) return 1.0;
  const std::vector<double> q = isotonic(n, k);
  dem::Random rng(0x6d6f6e6f746f6e65ULL);  // fixed: the same data give the same p-value
  constexpr int kDraws = 999;
  int extreme = 0;
  std::vector<int> kb(n.size());
  for (int b = 0; b < kDraws; ++b) {
    for (std::size_t i = 0; i < n.size(); ++i) {
      kb[i] = 0;
      for (int m = 0; m < n[i]; ++m) kb[i] += rng.uniform() < q[i] ? 1 : 0;
    }
    if (statistic(n, kb) >= g - 1e-9) ++extreme;
  }
  return (1.0 + extreme) / (1.0 + kDraws);
}

double clipped_width(double lo, double hi, double f_max) {
  return std::max(0.0, std::min(hi, f_max) - std::max(lo, 0.0));
}

int max_runs_of(const StatisticalSettings& s) {
  return s.max_runs - s.max_runs % s.replicates;
}

StatisticalSearch::StatisticalSearch(const StatisticalSettings& s, double f_max, double step,
                                     double slow_factor)
    : s_(s),
      f_max_(f_max),
      step_(step),
      slow_factor_(slow_factor),
      model_(f_max, s.level, s.confidence, OnsetModel::Grid::for_step(f_max, step)) {
  if (s.replicates < 1 || !(step > 0.0) || s.max_runs < 2 * s.replicates)
    throw std::invalid_argument("statistical search: bad settings");
}

std::vector<FrequencyCount> counts_of(const std::vector<RunOutcome>& runs) {
  std::map<double, FrequencyCount> by_f;
  for (const RunOutcome& a : runs) {
    FrequencyCount& c = by_f[a.request.f];
    c.f = a.request.f;
    if (a.unstable) continue;
    ++c.n;
    c.k += a.total ? 1 : 0;
  }
  std::vector<FrequencyCount> out;
  out.reserve(by_f.size());
  for (const auto& [f, c] : by_f) out.push_back(c);
  return out;
}

std::optional<double> StatisticalSearch::next_frequency(const OnsetFit& fit) const {
  const double conf = s_.confidence, doubt = 1.0 - conf;
  const std::vector<double> probed = probed_of(answers_, false);
  std::vector<double> grid;
  for (int i = 0; i * step_ < f_max_ - 1e-9; ++i) grid.push_back(i * step_);
  grid.push_back(f_max_);
  auto nearest_grid = [&](double f) {
    return *std::min_element(grid.begin(), grid.end(), [&](double a, double b) {
      return std::abs(a - f) < std::abs(b - f) - 1e-9;
    });
  };
  auto runs_at = [&](double f) {
    return std::count_if(answers_.begin(), answers_.end(),
                         [&](const RunOutcome& a) { return a.request.f == f; });
  };
  // An interval of a frequency: bisect the widest unprobed gap inside it, else replicate the
  // probed frequency in it nearest its median with the fewest runs; none once it is narrow.
  auto locate = [&](double lo, double median, double hi) -> std::optional<double> {
    if (const auto gap = widest_gap(probed, lo, hi, step_)) {
      const double f = nearest_grid(gap->middle);
      if (f > gap->a && f < gap->b) return f;
    }
    if (hi - lo <= s_.ci_width) return std::nullopt;
    std::optional<double> best;
    for (const double f : probed) {
      if (f < lo - step_ || f > hi + step_) continue;
      if (!best || runs_at(f) < runs_at(*best) ||
          (runs_at(f) == runs_at(*best) && std::abs(f - median) < std::abs(*best - median)))
        best = f;
    }
    return best ? best : std::optional<double>(nearest_grid(median));
  };
  switch (s_.target) {
    case Target::f_on:
      if (fit.p_effect <= doubt) return std::nullopt;  // vibration does nothing: decided
      if (fit.p_zero >= conf) return std::nullopt;     // flows unvibrated: no onset to find
      // Is there an effect? Ask the end whose P is less certain: f_max for the plateau, 0 Hz
      // for P0 (runs elsewhere tell little of P0 when packings are correlated).
      if (fit.p_effect < conf)
        return fit.p0.hi - fit.p0.lo > fit.p_max.hi - fit.p_max.lo ? 0.0 : f_max_;
      return locate(fit.f_on.lo, fit.f_on.median, fit.f_on.hi);
    case Target::f_crit: {
      if (std::max({fit.p_zero, fit.p_finite, fit.p_infinite}) < conf)
        return fit.p_zero >= doubt ? 0.0 : f_max_;
      if (fit.p_finite < conf) return std::nullopt;  // 0 or infinite, decided
      return locate(finite_part(fit.f_crit.lo, f_max_), finite_part(fit.f_crit.median, f_max_),
                    finite_part(fit.f_crit.hi, f_max_));
    }
    case Target::p_max:
      // The plateau is measured by new packings: blocks of new seeds at f_max, which lies on it
      // by definition (runs of the same packings at other frequencies add little).
      if (fit.p_max.hi - fit.p_max.lo <= s_.p_width) return std::nullopt;
      return f_max_;
  }
  return std::nullopt;
}

std::vector<RunRequest> StatisticalSearch::next() {
  if (outstanding_ > 0) throw std::logic_error("statistical search: the round is not answered yet");
  std::vector<RunRequest> round;
  if (done_) return round;
  if (!started_) {
    started_ = true;
    for (int r = 0; r < s_.replicates; ++r) round.push_back({0.0, r}), round.push_back({f_max_, r});
  } else {
    const bool any_counted = std::any_of(answers_.begin(), answers_.end(),
                                         [](const RunOutcome& a) { return !a.unstable; });
    std::optional<double> f;
    if (any_counted && requested_ + s_.replicates <= s_.max_runs)
      f = next_frequency(model_.fit(answers_));
    if (!f) {
      done_ = true;
      return round;
    }
    int already = 0;
    for (const RunOutcome& a : answers_) already += a.request.f == *f ? 1 : 0;
    const int block = (already + s_.replicates - 1) / s_.replicates;
    for (int r = 0; r < s_.replicates; ++r) round.push_back({*f, block * s_.replicates + r});
  }
  requested_ += static_cast<int>(round.size());
  outstanding_ = static_cast<int>(round.size());
  return round;
}

void StatisticalSearch::add(const RunRequest& r, bool total, bool unstable,
                            std::optional<double> t90_after_vib) {
  if (outstanding_ <= 0) throw std::logic_error("statistical search: an answer nobody asked for");
  --outstanding_;
  answers_.push_back({r, total, unstable, t90_after_vib});
}

StatisticalResult StatisticalSearch::result() const {
  return evaluate_runs(answers_, s_, f_max_, step_, slow_factor_);
}

StatisticalResult evaluate_runs(const std::vector<RunOutcome>& runs_in,
                                const StatisticalSettings& s, double f_max, double step,
                                double slow_factor) {
  // In a fixed order, so that nothing below depends on the order the runs finished in.
  std::vector<RunOutcome> runs = runs_in;
  std::sort(runs.begin(), runs.end(), [](const RunOutcome& a, const RunOutcome& b) {
    return a.request.replicate != b.request.replicate ? a.request.replicate < b.request.replicate
                                                      : a.request.f < b.request.f;
  });
  StatisticalResult out;
  for (const RunOutcome& a : runs) (a.unstable ? out.unstable : out.runs) += 1;
  if (out.runs == 0) {  // every run unstable: the posterior would be the prior, not a measurement
    out.kind = StatisticalResult::no_data;
    return out;
  }
  const OnsetModel model(f_max, s.level, s.confidence, OnsetModel::Grid::for_step(f_max, step));
  const OnsetFit fit = model.fit(runs, 61);
  out.p0 = fit.p0, out.p_max = fit.p_max, out.f_on = fit.f_on, out.f_crit = fit.f_crit;
  // P0 is observed directly, by the unvibrated runs, one a packing and the packings independent:
  // the share that emptied and its Jeffreys interval. The joint fit's interval is not used: its
  // P0 <= P_max constraint pushes it below the truth where vibration does nothing.
  const std::vector<FrequencyCount> data = counts_of(runs);
  for (const FrequencyCount& c : data)
    if (c.f == 0.0 && c.n > 0) {
      const BinomialEstimate e = jeffreys(c.k, c.n, s.confidence);
      out.p0 = {e.p, e.lo, e.hi};
    }
  out.p_zero = fit.p_zero, out.p_finite = fit.p_finite, out.p_infinite = fit.p_infinite;
  out.p_effect = fit.p_effect, out.rho = fit.rho;
  const double conf = out.confidence = s.confidence;
  out.kind = fit.p_zero >= conf       ? StatisticalResult::zero
             : fit.p_finite >= conf   ? StatisticalResult::finite
             : fit.p_infinite >= conf ? StatisticalResult::infinite
                                      : StatisticalResult::undetermined;
  const std::vector<double> probed = probed_of(runs, true);
  if (fit.p_effect >= conf)
    if (const auto gap = widest_gap(probed, fit.f_on.median, fit.f_on.median, step))
      out.onset_gap = std::make_pair(gap->a, gap->b);
  auto count_at = [&](double f) {
    for (const FrequencyCount& c : data)
      if (c.f == f) return c;
    return FrequencyCount{f, 0, 0};
  };
  if (out.kind == StatisticalResult::undetermined) {
    const FrequencyCount c = count_at(fit.p_zero >= 1.0 - conf ? 0.0 : f_max);
    out.decide = more_seeds(c.k, c.n, s.level, conf, s.replicates, c.f, f_max);
  }
  if (out.onset_gap) {
    if (!out.decide.empty()) out.decide += "; ";
    out.decide += "probe " + number(out.onset_gap->first, f_max) + "\u2013" +
                  number(out.onset_gap->second, f_max) + " Hz";
  }
  out.fit_p = goodness_of_fit_p(fit, runs);
  out.misfit = out.fit_p < kFitAlpha;
  out.monotonic_p = monotonicity_p_value(data);
  out.non_monotonic = out.monotonic_p < kMonotonicAlpha;
  out.curve = fit.curve;
  // "c" (Table 4: "discharged but significantly slower than for higher f"): the lowest vibrated
  // frequency whose runs mostly discharge totally, when its median discharge time after vibration
  // starts exceeds slow_factor times the fastest median of the flowing frequencies above it.
  std::map<double, std::vector<double>> delays;
  for (const RunOutcome& a : runs)
    if (a.total && !a.unstable && a.t90 && a.request.f > 0.0) delays[a.request.f].push_back(*a.t90);
  std::vector<std::pair<double, double>> flowing;  // (f, median delay), ascending f
  for (const FrequencyCount& c : data) {
    const auto d = delays.find(c.f);
    if (c.f <= 0.0 || 2 * c.k <= c.n || d == delays.end()) continue;  // mostly total
    flowing.emplace_back(c.f, median_of(d->second));
  }
  if (flowing.size() > 1) {
    double fastest_above = 1e300;
    for (std::size_t i = 1; i < flowing.size(); ++i)
      fastest_above = std::min(fastest_above, flowing[i].second);
    if (flowing.front().second > slow_factor * std::max(fastest_above, 1e-9))
      out.slow_f = flowing.front().first;
  }
  return out;
}

const char* to_string(StatisticalResult::Kind k) {
  switch (k) {
    case StatisticalResult::zero:
      return "zero";
    case StatisticalResult::finite:
      return "estimate";
    case StatisticalResult::infinite:
      return "infinite";
    case StatisticalResult::undetermined:
      return "undetermined";
    case StatisticalResult::no_data:
      return "no_data";
  }
  return "?";
}

std::string StatisticalResult::text(double f_max) const {
  std::string out;
  switch (kind) {
    case zero:
      out = "0 (P0 " + prob_interval(p0) + ")";
      break;
    case infinite:
      out = "\u221e(" + number(f_max, f_max) + ") (P_max " + prob_interval(p_max) + ")";
      break;
    case no_data:
      return "no data (" + std::to_string(unstable) + " unstable)";
    case undetermined:
      out = "undetermined: " + decide;
      break;
    case finite:
      out = fcrit_bound(f_crit.median, f_max) + " [" + fcrit_bound(f_crit.lo, f_max) + "\u2013" +
            fcrit_bound(f_crit.hi, f_max) + "]";
      break;
  }
  if (slow_f) out += ", c" + number(*slow_f, f_max);
  if (non_monotonic) out += " (non-monotonic)";
  if (misfit) out += " (misfit, p " + prob(fit_p) + ")";
  if (unstable > 0) out += " (" + std::to_string(unstable) + " unstable)";
  return out;
}

std::string StatisticalResult::onset_text(double f_max) const {
  if (kind == no_data) return "no data (" + std::to_string(unstable) + " unstable)";
  std::string on;
  if (p_effect < 1.0 - confidence)
    on = "no onset";
  else if (onset_gap)
    on = "on " + number(onset_gap->first, f_max) + "\u2013" + number(onset_gap->second, f_max) +
         " Hz (not probed)";
  else if (p_effect < confidence)
    on = "on ? (effect at P " + prob(p_effect) + ")";
  else
    on = "on " + number(f_on.median, f_max) + " [" + number(f_on.lo, f_max) + "\u2013" +
         number(f_on.hi, f_max) + "] Hz";
  return "P0 " + prob_interval(p0) + " \u00b7 " + on + " \u00b7 P_max " + prob_interval(p_max);
}

}  // namespace hopperflow::sweeps
