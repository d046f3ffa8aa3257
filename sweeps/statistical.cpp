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

// P(X <= k) for X ~ Binomial(n, p), 0 < p < 1, by summing the terms in log space.
double binomial_cdf(int k, int n, double p) {
  if (k < 0) return 0.0;
  if (k >= n) return 1.0;
  double sum = 0.0;
  for (int j = 0; j <= k; ++j)
    sum += std::exp(std::lgamma(n + 1.0) - std::lgamma(j + 1.0) - std::lgamma(n - j + 1.0) +
                    j * std::log(p) + (n - j) * std::log1p(-p));
  return std::min(1.0, sum);
}

// The p in (0, 1) where the decreasing function g(p) = target, by bisection.
template <class G>
double solve_decreasing(G&& g, double target) {
  double lo = 0.0, hi = 1.0;
  for (int it = 0; it < 200 && hi - lo > 1e-12; ++it) {
    const double mid = 0.5 * (lo + hi);
    (g(mid) > target ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace

BinomialEstimate clopper_pearson(int k, int n, double confidence) {
  if (n <= 0) return {std::nan(""), std::nan(""), std::nan("")};
  const double tail = 0.5 * (1.0 - confidence);
  BinomialEstimate e;
  e.p = static_cast<double>(k) / n;
  // lo: P(X >= k | lo) = tail; hi: P(X <= k | hi) = tail. Both tails fall as p falls / rises.
  e.lo = k == 0 ? 0.0
                : solve_decreasing([&](double p) { return binomial_cdf(k - 1, n, p); }, 1.0 - tail);
  e.hi = k == n ? 1.0 : solve_decreasing([&](double p) { return binomial_cdf(k, n, p); }, tail);
  return e;
}

namespace {

constexpr int kGridFc = 241;  // f_c nodes over [-f_max/2, 3 f_max/2]: 0.83 % of f_max apart
constexpr int kGridS = 25;    // log s nodes over [f_max/300, f_max/2]

// log sigma(z) and log(1 - sigma(z)) = log sigma(-z), without overflow.
double log_sigmoid(double z) {
  return z > 0 ? -std::log1p(std::exp(-z)) : z - std::log1p(std::exp(z));
}
double sigmoid(double z) {
  return z >= 0 ? 1.0 / (1.0 + std::exp(-z)) : std::exp(z) / (1.0 + std::exp(z));
}

// Weighted quantile of sorted values: the first value whose cumulative weight reaches q.
double weighted_quantile(const std::vector<double>& values, const std::vector<double>& cum,
                         double q) {
  const double target = q * cum.back();
  const auto it = std::lower_bound(cum.begin(), cum.end(), target);
  return values[static_cast<std::size_t>(
      std::min<std::ptrdiff_t>(it - cum.begin(), static_cast<std::ptrdiff_t>(values.size()) - 1))];
}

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

}  // namespace

namespace {
std::vector<double> normalised(const std::vector<double>& log_weight) {
  const double top = *std::max_element(log_weight.begin(), log_weight.end());
  std::vector<double> w(log_weight.size());
  double sum = 0.0;
  for (std::size_t j = 0; j < w.size(); ++j) sum += w[j] = std::exp(log_weight[j] - top);
  for (double& x : w) x /= sum;
  return w;
}
}  // namespace

LogisticPosterior::LogisticPosterior(double f_max, double level) : f_max_(f_max) {
  if (!(f_max > 0.0)) throw std::invalid_argument("f_max must be positive");
  if (!(level > 0.0 && level < 1.0)) throw std::invalid_argument("level must be in (0, 1)");
  const double logit = std::log(level / (1.0 - level));
  const double s_lo = std::log(f_max / 300.0), s_hi = std::log(f_max / 2.0);
  nodes_.reserve(static_cast<std::size_t>(kGridFc) * kGridS);
  for (int i = 0; i < kGridFc; ++i) {
    const double f_c = -0.5 * f_max + 2.0 * f_max * i / (kGridFc - 1);
    for (int j = 0; j < kGridS; ++j) {
      const double s = std::exp(s_lo + (s_hi - s_lo) * j / (kGridS - 1));
      nodes_.push_back({f_c, s, f_c + s * logit});
    }
  }
  std::stable_sort(nodes_.begin(), nodes_.end(),
                   [](const Node& a, const Node& b) { return a.f_crit < b.f_crit; });
  log_weight_.assign(nodes_.size(), 0.0);
  weight_ = normalised(log_weight_);
}

void LogisticPosterior::set_data(const std::vector<FrequencyCount>& data, double design_effect) {
  design_effect_ = std::max(1.0, design_effect);
  const double scale = 1.0 / design_effect_;
  for (std::size_t j = 0; j < nodes_.size(); ++j) {
    double ll = 0.0;
    for (const FrequencyCount& c : data) {
      const double z = (c.f - nodes_[j].f_c) / nodes_[j].s;
      ll += c.k * log_sigmoid(z) + (c.n - c.k) * log_sigmoid(-z);  // binomial likelihood
    }
    log_weight_[j] = scale * ll;
  }
  weight_ = normalised(log_weight_);
}

LogisticPosterior::Interval LogisticPosterior::quantiles(const std::vector<double>& weight,
                                                         double confidence) const {
  std::vector<double> values(nodes_.size()), cum(nodes_.size());
  double c = 0.0;
  for (std::size_t j = 0; j < nodes_.size(); ++j) {
    values[j] = nodes_[j].f_crit;
    cum[j] = c += weight[j];
  }
  return {weighted_quantile(values, cum, 0.5),
          weighted_quantile(values, cum, 0.5 * (1.0 - confidence)),
          weighted_quantile(values, cum, 0.5 * (1.0 + confidence))};
}

LogisticPosterior::Interval LogisticPosterior::fcrit(double confidence) const {
  return quantiles(weight_, confidence);
}

LogisticPosterior::Interval LogisticPosterior::probability(double f, double confidence) const {
  // Quantiles of P(total | f) over the posterior from a histogram of 4000 bins; each bin stands
  // for the weighted mean of the P values that fall in it (so 0 and 1 come out as themselves).
  constexpr int kBins = 4000;
  std::vector<double> cum(kBins, 0.0), values(kBins, 0.0);
  for (std::size_t j = 0; j < nodes_.size(); ++j) {
    const double p = sigmoid((f - nodes_[j].f_c) / nodes_[j].s);
    const auto b = static_cast<std::size_t>(std::min(kBins - 1, static_cast<int>(p * kBins)));
    cum[b] += weight_[j];
    values[b] += weight_[j] * p;
  }
  double c = 0.0;
  for (std::size_t b = 0; b < cum.size(); ++b) {
    values[b] = cum[b] > 0.0 ? values[b] / cum[b] : (b + 0.5) / kBins;
    cum[b] = c += cum[b];
  }
  return {weighted_quantile(values, cum, 0.5),
          weighted_quantile(values, cum, 0.5 * (1.0 - confidence)),
          weighted_quantile(values, cum, 0.5 * (1.0 + confidence))};
}

double LogisticPosterior::expected_width(double f, int n, double confidence) const {
  const std::vector<double>& w = weight_;
  // Nodes that carry weight, in f_crit order (the rest cannot move a quantile visibly).
  std::vector<std::size_t> live;
  for (std::size_t j = 0; j < w.size(); ++j)
    if (w[j] > 1e-12) live.push_back(j);
  std::vector<double> lp(live.size()), lq(live.size());
  for (std::size_t i = 0; i < live.size(); ++i) {
    const double z = (f - nodes_[live[i]].f_c) / nodes_[live[i]].s;
    lp[i] = log_sigmoid(z) / design_effect_;
    lq[i] = log_sigmoid(-z) / design_effect_;
  }
  const double q_lo = 0.5 * (1.0 - confidence), q_hi = 0.5 * (1.0 + confidence);
  double expected = 0.0;
  std::vector<double> cum(live.size()), predictive, widths;
  for (int k = 0; k <= n; ++k) {
    // Posterior after k totals of n: w (p^k (1 - p)^(n - k))^(1 / design effect), the new runs
    // tempered as the old ones. Its sum times C(n, k) is P(k) (exactly so at design effect 1;
    // otherwise the predictive weights are renormalised below).
    double c = 0.0;
    for (std::size_t i = 0; i < live.size(); ++i)
      cum[i] = c += w[live[i]] * std::exp(k * lp[i] + (n - k) * lq[i]);
    if (!(c > 0.0)) continue;
    double choose = 1.0;
    for (int m = 1; m <= k; ++m) choose = choose * (n - k + m) / m;
    predictive.push_back(choose * c);
    auto at = [&](double q) {
      const auto it = std::lower_bound(cum.begin(), cum.end(), q * c);
      const std::size_t i =
          std::min<std::size_t>(static_cast<std::size_t>(it - cum.begin()), live.size() - 1);
      return nodes_[live[i]].f_crit;
    };
    widths.push_back(clipped_width(at(q_lo), at(q_hi), f_max_));
  }
  double total = 0.0;
  for (std::size_t m = 0; m < widths.size(); ++m)
    expected += predictive[m] * widths[m], total += predictive[m];
  return total > 0.0 ? expected / total : 0.0;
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
    : s_(s), f_max_(f_max), step_(step), slow_factor_(slow_factor) {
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

LogisticPosterior fit_runs(const std::vector<RunOutcome>& runs_in, double f_max, double level,
                           double* design_effect) {
  // In a fixed order, so that the sums below do not depend on the order the runs finished in.
  std::vector<RunOutcome> runs = runs_in;
  std::sort(runs.begin(), runs.end(), [](const RunOutcome& a, const RunOutcome& b) {
    return a.request.replicate != b.request.replicate ? a.request.replicate < b.request.replicate
                                                      : a.request.f < b.request.f;
  });
  const std::vector<FrequencyCount> data = counts_of(runs);
  LogisticPosterior post(f_max, level);
  post.set_data(data);
  // Deviations from the frequency's own mean, so that a packing effect is measured and not the
  // misfit of the curve.
  std::map<double, double> mean_at;
  for (const FrequencyCount& c : data)
    if (c.n > 0) mean_at[c.f] = static_cast<double>(c.k) / c.n;
  std::map<int, std::vector<double>> residuals;
  for (const RunOutcome& a : runs)
    if (!a.unstable)
      residuals[a.request.replicate].push_back((a.total ? 1.0 : 0.0) - mean_at[a.request.f]);
  double cross = 0.0, pairs = 0.0, square = 0.0, counted = 0.0, m2 = 0.0;
  for (const auto& [r, e] : residuals) {
    const double sum = std::accumulate(e.begin(), e.end(), 0.0);
    double sq = 0.0;
    for (double x : e) sq += x * x;
    cross += sum * sum - sq;  // sum over ordered pairs i != j of e_i e_j
    pairs += static_cast<double>(e.size()) * (e.size() - 1.0);
    square += sq;
    counted += static_cast<double>(e.size());
    m2 += static_cast<double>(e.size()) * e.size();
  }
  double de = 1.0;
  if (pairs > 0.0 && square > 0.0) {
    const double rho = std::clamp((cross / pairs) / (square / counted), 0.0, 1.0);
    de = 1.0 + (m2 / counted - 1.0) * rho;
  }
  if (de > 1.0) post.set_data(data, de);
  if (design_effect) *design_effect = de;
  return post;
}

std::vector<RunRequest> StatisticalSearch::next() {
  if (outstanding_ > 0) throw std::logic_error("statistical search: the round is not answered yet");
  std::vector<RunRequest> round;
  if (done_) return round;
  if (!started_) {
    started_ = true;
    for (int r = 0; r < s_.replicates; ++r) round.push_back({0.0, r}), round.push_back({f_max_, r});
  } else {
    const LogisticPosterior post = fit_runs(answers_, f_max_, s_.level);
    const LogisticPosterior::Interval ci = post.fcrit(s_.confidence);
    const bool any_counted =
        std::any_of(answers_.begin(), answers_.end(), [](const Answer& a) { return !a.unstable; });
    if (!any_counted || clipped_width(ci.lo, ci.hi, f_max_) <= s_.ci_width ||
        requested_ + s_.replicates > s_.max_runs) {
      done_ = true;
      return round;
    }
    // The grid frequency whose next block of replicates is expected to narrow the interval most
    // (ties: nearest the median, then the lower frequency).
    double best_f = 0.0, best_width = 1e300, best_distance = 1e300;
    std::vector<double> candidates;
    for (int i = 0; i * step_ < f_max_ - 1e-9; ++i) candidates.push_back(i * step_);
    candidates.push_back(f_max_);
    for (const double f : candidates) {
      const double width = post.expected_width(f, s_.replicates, s_.confidence);
      const double distance = std::abs(f - ci.median);
      if (width < best_width - 1e-9 ||
          (width < best_width + 1e-9 && distance < best_distance - 1e-9))
        best_f = f, best_width = width, best_distance = distance;
    }
    int already = 0;
    for (const Answer& a : answers_) already += a.request.f == best_f ? 1 : 0;
    const int block = (already + s_.replicates - 1) / s_.replicates;
    for (int r = 0; r < s_.replicates; ++r) round.push_back({best_f, block * s_.replicates + r});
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
  StatisticalResult out;
  const std::vector<FrequencyCount> data = counts();
  const LogisticPosterior post = fit_runs(answers_, f_max_, s_.level, &out.design_effect);
  const LogisticPosterior::Interval ci = post.fcrit(s_.confidence);
  out.estimate = ci.median, out.lo = ci.lo, out.hi = ci.hi;
  // P(total | 0) >= level exactly when f_crit <= 0; P(total | f_max) < level when f_crit > f_max.
  if (ci.median <= 0.0)
    out.kind = StatisticalResult::zero;
  else if (ci.median > f_max_)
    out.kind = StatisticalResult::infinite;
  if (out.kind != StatisticalResult::finite) {
    const auto p =
        post.probability(out.kind == StatisticalResult::zero ? 0.0 : f_max_, s_.confidence);
    out.p_edge = p.median, out.p_edge_lo = p.lo, out.p_edge_hi = p.hi;
  }
  for (const Answer& a : answers_) (a.unstable ? out.unstable : out.runs) += 1;
  if (out.runs == 0) {  // every run unstable: the posterior would be the prior, not a measurement
    out.kind = StatisticalResult::no_data;
    return out;
  }
  out.monotonic_p = monotonicity_p_value(data);
  out.non_monotonic = out.monotonic_p < kMonotonicAlpha;
  constexpr int kCurvePoints = 61;
  for (int i = 0; i < kCurvePoints; ++i) {
    const double f = f_max_ * i / (kCurvePoints - 1);
    const auto p = post.probability(f, s_.confidence);
    out.curve.push_back({f, p.median, p.lo, p.hi});
  }
  // "c" (Table 4: "discharged but significantly slower than for higher f"): the lowest vibrated
  // frequency whose runs mostly discharge totally, when its median discharge time after vibration
  // starts exceeds slow_factor times the fastest median of the flowing frequencies above it.
  std::map<double, std::vector<double>> delays;
  for (const Answer& a : answers_)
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
    if (flowing.front().second > slow_factor_ * std::max(fastest_above, 1e-9))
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
    case StatisticalResult::no_data:
      return "no_data";
  }
  return "?";
}

std::string StatisticalResult::text(double f_max) const {
  std::string out;
  switch (kind) {
    case zero:
      out = "0 (P " + prob(p_edge) + " [" + prob(p_edge_lo) + "\u2013" + prob(p_edge_hi) + "])";
      break;
    case infinite:
      out = "\u221e(" + number(f_max, f_max) + ") (P " + prob(p_edge) + " [" + prob(p_edge_lo) +
            "\u2013" + prob(p_edge_hi) + "])";
      break;
    case no_data:
      return "no data (" + std::to_string(unstable) + " unstable)";
    case finite:
      out = number(estimate, f_max) + " [" + number(std::max(lo, 0.0), f_max) + "\u2013" +
            number(std::min(hi, f_max), f_max) + (hi > f_max ? "+" : "") + "]";
      break;
  }
  if (slow_f) out += ", c" + number(*slow_f, f_max);
  if (non_monotonic) out += " (non-monotonic)";
  if (unstable > 0) out += " (" + std::to_string(unstable) + " unstable)";
  return out;
}

}  // namespace hopperflow::sweeps
