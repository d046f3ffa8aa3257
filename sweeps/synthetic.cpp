#include "sweeps/synthetic.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "common/median.hpp"

namespace hopperflow::sweeps {
namespace {

double log_uniform(dem::Random& rng, double lo, double hi) {
  return std::exp(rng.uniform(std::log(lo), std::log(hi)));
}
constexpr double kShiftSd = 1.5;  // random_effect: sd of a packing's logit shift

}  // namespace

const char* to_string(Generator g) {
  switch (g) {
    case Generator::logistic:
      return "logistic";
    case Generator::plateau:
      return "plateau";
    case Generator::jump:
      return "jump";
    case Generator::wavy:
      return "wavy packings";
    case Generator::random_effect:
      return "random effect";
    case Generator::no_effect:
      return "no effect";
  }
  return "?";
}

SyntheticCell::SyntheticCell(Generator g, dem::Random& rng, double f_max, double level)
    : g_(g), f_max_(f_max), level_(level) {
  const double hz = f_max / 150.0;  // the ranges below are for f_max = 150 Hz
  auto start = [&] { return rng.uniform() < 0.5 ? 0.0 : rng.uniform(0.0, 0.3); };
  switch (g) {
    case Generator::logistic:
      f_on_ = rng.uniform(0.13, 0.7) * f_max;
      w_ = log_uniform(rng, f_max / 300.0, std::min(f_max / 8.0, (f_max - f_on_) / 4.0));
      break;
    case Generator::plateau:
    case Generator::wavy:
      p0_ = start();
      p_max_ = rng.uniform(p0_ + 0.15, 0.95);
      f_on_ = rng.uniform(0.1, 0.75) * f_max;
      w_ = log_uniform(rng, 1.0 * hz, 15.0 * hz);
      break;
    case Generator::jump:
      p0_ = start();
      p_max_ = rng.uniform(p0_ + 0.2, 1.0);
      f_on_ = rng.uniform(0.1, 0.85) * f_max;
      w_ = 0.2 * hz;
      break;
    case Generator::random_effect:
      p0_ = rng.uniform(0.01, 0.2);
      p_max_ = rng.uniform(0.4, 0.95);
      f_on_ = rng.uniform(0.1, 0.75) * f_max;
      w_ = log_uniform(rng, 1.0 * hz, 15.0 * hz);
      break;
    case Generator::no_effect:
      p0_ = p_max_ = rng.uniform() < 0.4 ? 0.0 : rng.uniform();
      break;
  }
}

double SyntheticCell::curve(double f) const {
  if (g_ == Generator::logistic) return logistic((f - f_on_) / w_);
  if (f <= 0.0) return p0_;
  return p0_ + (p_max_ - p0_) * logistic((f - f_on_) / w_);
}

double SyntheticCell::p(double f) const {
  if (g_ != Generator::random_effect) return curve(f);
  // E over the packing's shift b ~ N(0, sd^2) of logistic(logit(curve) + b), by quadrature.
  const double c = curve(f), logit = std::log(c / (1.0 - c));
  double sum = 0.0, weights = 0.0;
  for (int i = -240; i <= 240; ++i) {
    const double z = i / 40.0, w = std::exp(-0.5 * z * z);
    sum += w * logistic(logit + kShiftSd * z), weights += w;
  }
  return sum / weights;
}

double SyntheticCell::crossing(double target) const {
  if (p(0.0) >= target) return 0.0;
  double lo = 0.0, hi = f_max_;
  for (int i = 0; i < 100; ++i) {
    const double mid = 0.5 * (lo + hi);
    (p(mid) >= target ? hi : lo) = mid;
  }
  return hi;
}

double SyntheticCell::f_on() const {
  return crossing(0.5 * (p0() + p_max()));
}

double SyntheticCell::f_crit() const {
  if (p0() >= level_) return kFcritZero;
  if (p_max() < level_) return kFcritInfinite;
  return crossing(level_);
}

bool SyntheticCell::total(double f, int replicate, dem::Random& rng) {
  while (static_cast<int>(packings_.size()) <= replicate)
    packings_.push_back({rng.uniform(), 2.0 * std::numbers::pi * rng.uniform(), rng.normal()});
  const Packing& k = packings_[static_cast<std::size_t>(replicate)];
  switch (g_) {
    case Generator::logistic:
      return (rng.uniform() < 0.5 ? k.u : rng.uniform()) < p(f);
    case Generator::jump:
      return k.u < p(f);
    case Generator::wavy: {
      const double base = p(f), amplitude = 0.8 * std::min(base, 1.0 - base);
      return rng.uniform() <
             base + amplitude * std::sin(2.0 * std::numbers::pi * f / (f_max_ / 3.0) + k.phase);
    }
    case Generator::random_effect: {
      const double c = curve(f);
      if (c <= 0.0 || c >= 1.0) return rng.uniform() < c;
      return rng.uniform() < logistic(std::log(c / (1.0 - c)) + kShiftSd * k.shift);
    }
    case Generator::plateau:
    case Generator::no_effect:
      break;
  }
  return rng.uniform() < p(f);
}

StatisticalResult run_adaptive(SyntheticCell& cell, const StatisticalSettings& s, double f_max,
                               double step, dem::Random& rng) {
  StatisticalSearch search(s, f_max, step);
  for (std::vector<RunRequest> round = search.next(); !round.empty(); round = search.next())
    for (const RunRequest& r : round) search.add(r, cell.total(r.f, r.replicate, rng), false);
  return search.result();
}

namespace {

struct Accumulator {
  QuantityCoverage* q;
  double sum = 0.0, sum2 = 0.0;
  void add(const Estimate& e, double truth, bool at_bound, bool stated) {
    const bool covered = e.lo - 1e-9 <= truth && truth <= e.hi + 1e-9;
    if (at_bound)
      ++q->at_bound, q->at_bound_covered += covered ? 1 : 0;
    else
      ++q->cells, q->covered += covered ? 1 : 0;
    if (stated && std::isfinite(truth) && std::isfinite(e.median) && truth != kFcritZero &&
        e.median != kFcritZero) {
      const double err = e.median - truth;
      sum += err, sum2 += err * err, ++q->stated;
    }
  }
  void finish() {
    if (q->stated == 0) return;
    q->bias = sum / q->stated;
    const double sd = std::sqrt(std::max(0.0, sum2 / q->stated - q->bias * q->bias));
    q->bias_se = sd / std::sqrt(static_cast<double>(q->stated));
  }
};

bool near_bound(double p) {
  return p < kBoundBand || p > 1.0 - kBoundBand;
}

int class_of(double f_crit) {
  return f_crit == kFcritZero ? 0 : std::isinf(f_crit) ? 2 : 1;
}

}  // namespace

CoverageStudy coverage_study(Generator g, int cells, const StatisticalSettings& s, double f_max,
                             double step, std::uint64_t seed) {
  dem::Random rng(seed);
  CoverageStudy out;
  out.generator = g;
  out.cells = cells;
  Accumulator p0{&out.p0}, p_max{&out.p_max}, f_on{&out.f_on}, f_crit{&out.f_crit};
  std::vector<double> runs;
  double rho = 0.0;
  for (int k = 0; k < cells; ++k) {
    SyntheticCell cell(g, rng, f_max, s.level);
    const StatisticalResult r = run_adaptive(cell, s, f_max, step, rng);
    p0.add(r.p0, cell.p0(), near_bound(cell.p0()), true);
    p_max.add(r.p_max, cell.p_max(), near_bound(cell.p_max()), true);
    const bool onset_stated = r.p_effect >= s.confidence && !r.onset_gap;
    if (cell.has_onset()) f_on.add(r.f_on, cell.f_on(), false, onset_stated);
    f_crit.add(r.f_crit, cell.f_crit(), class_of(cell.f_crit()) != 1,
               r.kind == StatisticalResult::finite);
    const int stated = r.kind == StatisticalResult::zero       ? 0
                       : r.kind == StatisticalResult::finite   ? 1
                       : r.kind == StatisticalResult::infinite ? 2
                                                               : -1;
    if (stated >= 0) {
      ++out.stated;
      out.wrong += stated != class_of(cell.f_crit()) ? 1 : 0;
    }
    runs.push_back(r.runs);
    rho += r.rho;
  }
  for (Accumulator* a : {&p0, &p_max, &f_on, &f_crit}) a->finish();
  out.median_runs = median_of(runs);
  out.mean_rho = cells > 0 ? rho / cells : 0.0;
  return out;
}

}  // namespace hopperflow::sweeps
