#include "sweeps/collapse.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <set>

#include "common/format.hpp"

namespace hopperflow::sweeps {

double IsotonicFit::at(double q) const {
  if (x.empty()) return 0.5;
  if (q <= x.front()) return p.front();
  if (q >= x.back()) return p.back();
  const std::size_t j =
      static_cast<std::size_t>(std::upper_bound(x.begin(), x.end(), q) - x.begin());
  const double w = (q - x[j - 1]) / (x[j] - x[j - 1]);
  return (1.0 - w) * p[j - 1] + w * p[j];
}

IsotonicFit isotonic(std::vector<std::pair<double, bool>> points) {
  std::sort(points.begin(), points.end());
  struct Block {
    double k = 0.0;
    int n = 0;
    std::vector<std::size_t> xs;  // indices of the distinct x it pools
  };
  IsotonicFit fit;
  std::vector<double> k;  // totals at each distinct x
  for (const auto& [x, total] : points) {
    if (fit.x.empty() || x != fit.x.back()) {
      fit.x.push_back(x);
      fit.n.push_back(0);
      k.push_back(0.0);
    }
    ++fit.n.back();
    k.back() += total ? 1.0 : 0.0;
  }
  // Pool adjacent violators: merge a block into the one before while its mean is lower.
  std::vector<Block> blocks;
  for (std::size_t i = 0; i < fit.x.size(); ++i) {
    blocks.push_back({k[i], fit.n[i], {i}});
    while (blocks.size() > 1) {
      const Block& b = blocks.back();
      const Block& a = blocks[blocks.size() - 2];
      if (a.k * b.n <= b.k * a.n) break;  // a's mean <= b's: in order
      Block merged{a.k + b.k, a.n + b.n, a.xs};
      merged.xs.insert(merged.xs.end(), b.xs.begin(), b.xs.end());
      blocks.pop_back();
      blocks.back() = std::move(merged);
    }
  }
  fit.p.assign(fit.x.size(), 0.0);
  for (const Block& b : blocks)
    for (std::size_t i : b.xs) fit.p[i] = (b.k + 0.5) / (b.n + 1.0);
  return fit;
}

double CollapseVariable::of(const Trial& t) const {
  return a * std::log(t.A) + b * std::log(2.0 * std::numbers::pi * t.f);
}

std::vector<CollapseVariable> collapse_variables() {
  return {{"A (displacement)", 1.0, 0.0},
          {"Gamma = A w^2 / g (acceleration)", 1.0, 2.0},
          {"v = A w (surface speed)", 1.0, 1.0},
          {"f (cycles in the window)", 0.0, 1.0}};
}

namespace {

double log_loss(double p, bool total) {
  return -std::log(total ? p : 1.0 - p);
}

// The held-out loss of every trial, in the order given.
std::vector<double> held_out_losses(const std::vector<Trial>& trials,
                                    const std::optional<CollapseVariable>& variable) {
  std::set<int> seeds;
  for (const Trial& t : trials) seeds.insert(t.seed);
  // The reference: one curve in ln f per amplitude (its group); a variable: one curve for all.
  auto group = [&](const Trial& t) { return variable ? 0.0 : t.A; };
  auto x = [&](const Trial& t) {
    return variable ? variable->of(t) : std::log(2.0 * std::numbers::pi * t.f);
  };
  std::vector<double> loss(trials.size(), 0.0);
  for (int held : seeds) {
    std::map<double, std::vector<std::pair<double, bool>>> train;
    for (const Trial& t : trials)
      if (t.seed != held) train[group(t)].push_back({x(t), t.total});
    std::map<double, IsotonicFit> fits;
    for (auto& [g, points] : train) fits[g] = isotonic(std::move(points));
    for (std::size_t i = 0; i < trials.size(); ++i) {
      const Trial& t = trials[i];
      if (t.seed != held) continue;
      const auto fit = fits.find(group(t));
      loss[i] = log_loss(fit == fits.end() ? 0.5 : fit->second.at(x(t)), t.total);
    }
  }
  return loss;
}

}  // namespace

CollapseScore cross_validated(const std::vector<Trial>& trials,
                              const std::optional<CollapseVariable>& variable) {
  CollapseScore s;
  s.trials = static_cast<int>(trials.size());
  if (trials.empty()) return s;
  const std::vector<double> mine = held_out_losses(trials, variable);
  const std::vector<double> ref = held_out_losses(trials, std::nullopt);
  // Differences summed per held-out seed: the seeds are the independent units.
  std::map<int, double> by_seed;
  for (std::size_t i = 0; i < trials.size(); ++i) {
    s.loss += mine[i];
    s.delta += mine[i] - ref[i];
    by_seed[trials[i].seed] += mine[i] - ref[i];
  }
  const double n = static_cast<double>(trials.size()), K = static_cast<double>(by_seed.size());
  const double mean = s.delta / K;
  double var = 0.0;
  for (const auto& [seed, d] : by_seed) var += (d - mean) * (d - mean);
  var = K > 1 ? var / (K - 1) : 0.0;
  s.loss /= n;
  s.delta /= n;
  s.delta_se = std::sqrt(K * var) / n;
  return s;
}

namespace {
// The standard normal quantile, by bisection on its distribution function.
double normal_quantile(double p) {
  double lo = -10.0, hi = 10.0;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (0.5 * std::erfc(-mid / std::numbers::sqrt2) < p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}
}  // namespace

SurvivalCurve kaplan_meier(const std::vector<std::pair<double, bool>>& durations,
                           double confidence) {
  SurvivalCurve c;
  c.at_risk = static_cast<int>(durations.size());
  std::map<double, std::pair<int, int>> at;  // time -> (events, censored)
  for (const auto& [t, event] : durations) (event ? at[t].first : at[t].second) += 1;
  const double z = normal_quantile(0.5 + 0.5 * confidence);
  double s = 1.0, greenwood = 0.0;
  int risk = c.at_risk;
  for (const auto& [t, counts] : at) {
    const auto [d, censored] = counts;
    if (d > 0) {
      s *= 1.0 - static_cast<double>(d) / risk;
      if (risk > d) greenwood += static_cast<double>(d) / (static_cast<double>(risk) * (risk - d));
      c.events += d;
      c.t.push_back(t);
      c.s.push_back(s);
      if (s > 0.0 && s < 1.0) {
        const double ls = std::log(s), half = z * std::sqrt(greenwood) / std::abs(ls);
        c.lo.push_back(std::pow(s, std::exp(half)));
        c.hi.push_back(std::pow(s, std::exp(-half)));
      } else {
        c.lo.push_back(s);
        c.hi.push_back(s);
      }
      if (!c.median && s <= 0.5) c.median = t;
    }
    risk -= d + censored;
  }
  return c;
}

std::string km_median_text(const std::vector<std::pair<double, bool>>& durations,
                           double confidence) {
  const SurvivalCurve km = kaplan_meier(durations, confidence);
  if (!km.median) return "\u2013";
  std::string lo = "\u2013", hi = "\u2026";
  for (std::size_t i = 0; i < km.t.size(); ++i)
    if (km.lo[i] <= 0.5) {
      lo = fixed(km.t[i], 3);
      break;
    }
  for (std::size_t i = 0; i < km.t.size(); ++i)
    if (km.hi[i] <= 0.5) {
      hi = fixed(km.t[i], 3);
      break;
    }
  return fixed(*km.median, 3) + " [" + lo + "\u2013" + hi + "]";
}

}  // namespace hopperflow::sweeps
