#include "sweeps/onset.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>

#include "dem/random.hpp"

namespace hopperflow::sweeps {

namespace {

// The q-quantile of a distribution given as masses on the grid a, a + h, ..., each spread evenly
// over its bin [v - h/2, v + h/2] clipped to [a, a + (n - 1) h]. A quantile in the half-bin of
// an end node is that end: the end node stands for the boundary value itself (P0 = 0 exactly,
// a plateau of 1), which an interval must be able to reach, as an exact binomial one does.
double grid_quantile(const std::vector<double>& mass, double a, double h, double q) {
  const double total = [&] {
    double t = 0.0;
    for (double m : mass) t += m;
    return t;
  }();
  const double b = a + h * static_cast<double>(mass.size() - 1);
  double cum = 0.0;
  for (std::size_t i = 0; i < mass.size(); ++i) {
    const double next = cum + mass[i] / total;
    if (next >= q && mass[i] > 0.0) {
      const double v = a + h * static_cast<double>(i);
      if (i == 0) return a;
      if (i + 1 == mass.size()) return b;
      const double lo = v - 0.5 * h, hi = v + 0.5 * h;
      return lo + (hi - lo) * std::clamp((q - cum) / (next - cum), 0.0, 1.0);
    }
    cum = next;
  }
  return b;
}

Estimate grid_estimate(const std::vector<double>& mass, double a, double h, double confidence) {
  return {grid_quantile(mass, a, h, 0.5), grid_quantile(mass, a, h, 0.5 * (1.0 - confidence)),
          grid_quantile(mass, a, h, 0.5 * (1.0 + confidence))};
}

}  // namespace

// The runs that count, as packings: each replicate's outcome at every probed frequency (-1: not
// run there), identical packings merged with their multiplicity.
struct Packings {
  std::vector<double> f;                                           // probed frequencies, ascending
  std::vector<std::pair<std::vector<signed char>, int>> patterns;  // outcome by f, count
};

static Packings packings_of(const std::vector<RunOutcome>& runs) {
  Packings out;
  for (const RunOutcome& r : runs)
    if (!r.unstable) out.f.push_back(r.request.f);
  std::sort(out.f.begin(), out.f.end());
  out.f.erase(std::unique(out.f.begin(), out.f.end()), out.f.end());
  std::map<int, std::vector<signed char>> by_replicate;
  for (const RunOutcome& r : runs) {
    if (r.unstable) continue;
    auto& pattern = by_replicate[r.request.replicate];
    pattern.resize(out.f.size(), -1);
    const auto at = std::lower_bound(out.f.begin(), out.f.end(), r.request.f) - out.f.begin();
    pattern[static_cast<std::size_t>(at)] = r.total ? 1 : 0;
  }
  std::map<std::vector<signed char>, int> merged;
  for (const auto& [replicate, pattern] : by_replicate) ++merged[pattern];
  out.patterns.assign(merged.begin(), merged.end());
  return out;
}

OnsetModel::Grid OnsetModel::Grid::for_step(double f_max, double step) {
  Grid g;
  g.f_on = std::clamp(static_cast<int>(std::ceil(4.0 * f_max / step)) + 1, 2, 601);
  return g;
}

OnsetModel::OnsetModel(double f_max, double level, double confidence, Grid grid)
    : f_max_(f_max), level_(level), confidence_(confidence), grid_(grid) {
  if (!(f_max > 0.0)) throw std::invalid_argument("f_max must be positive");
  if (!(level > 0.0 && level < 1.0)) throw std::invalid_argument("level must be in (0, 1)");
  if (!(confidence > 0.0 && confidence < 1.0))
    throw std::invalid_argument("confidence must be in (0, 1)");
  if (grid.p < 2 || grid.f_on < 2 || grid.w < 2 || grid.rho < 2)
    throw std::invalid_argument("onset grid: at least 2 nodes per parameter");
  for (int i = 0; i < grid.p; ++i) p_values_.push_back(static_cast<double>(i) / (grid.p - 1));
  for (int i = 0; i < grid.f_on; ++i) f_on_values_.push_back(f_max * i / (grid.f_on - 1));
  for (int i = 0; i < grid.rho; ++i) rho_values_.push_back(static_cast<double>(i) / (grid.rho - 1));
  const double w_lo = std::log(f_max / 300.0), w_hi = std::log(f_max / 4.0);
  for (int i0 = 0; i0 < grid.p; ++i0)
    for (int im = i0; im < grid.p; ++im)
      for (int ion = 0; ion < grid.f_on; ++ion)
        for (int iw = 0; iw < grid.w; ++iw) {
          Node n{};
          n.p0 = static_cast<float>(p_values_[static_cast<std::size_t>(i0)]);
          n.p_max = static_cast<float>(p_values_[static_cast<std::size_t>(im)]);
          n.f_on = static_cast<float>(f_on_values_[static_cast<std::size_t>(ion)]);
          n.w = static_cast<float>(std::exp(w_lo + (w_hi - w_lo) * iw / (grid.w - 1)));
          n.i0 = static_cast<unsigned short>(i0);
          // f_crit(level): 0 if P0 reaches it; infinite if the curve does not by f_max.
          double fc = kFcritInfinite;
          if (n.p0 >= level) {
            fc = kFcritZero;
          } else if (n.p_max > level) {
            const double u = (level - n.p0) / (n.p_max - n.p0);
            const double f = n.f_on + n.w * std::log(u / (1.0 - u));
            if (u < 1.0 - 1e-9 && f <= f_max) fc = std::max(0.0, f);
          }
          n.f_crit = static_cast<float>(fc);
          // The reported plateau and onset, as SPEC section 4 defines them on [0, f_max].
          n.p_end = static_cast<float>(p_at(n, f_max));
          n.f_half = n.f_on;
          if (n.p_end - n.p0 > 1e-6) {
            const double u = 0.5 * (n.p_end - n.p0) / (n.p_max - n.p0);
            n.f_half =
                static_cast<float>(std::clamp(n.f_on + n.w * std::log(u / (1.0 - u)), 0.0, f_max));
          }
          nodes_.push_back(n);
        }
}

double OnsetModel::p_at(const Node& n, double f) const {
  if (f <= 0.0) return n.p0;
  return n.p0 + (n.p_max - n.p0) * logistic((f - n.f_on) / n.w);
}

std::vector<double> OnsetModel::log_posterior(const Packings& data) const {
  const std::size_t nf = data.f.size(), nr = rho_values_.size();
  std::vector<double> out(nodes_.size() * nr, 0.0);
  std::vector<double> p(nf), lp(nf), lq(nf);
  constexpr double kTiny = 1e-300;
  for (std::size_t j = 0; j < nodes_.size(); ++j) {
    for (std::size_t i = 0; i < nf; ++i) {
      p[i] = p_at(nodes_[j], data.f[i]);
      const double c = std::clamp(p[i], 1e-12, 1.0 - 1e-12);
      lp[i] = std::log(c), lq[i] = std::log1p(-c);
    }
    double* ll = &out[j * nr];
    for (const auto& [pattern, count] : data.patterns) {
      // Independent frequencies: the product of the runs' probabilities. Threshold-like: one U
      // below P at every total run and above it at every other, P(U in [max P_0, min P_1]).
      double log_indep = 0.0, min_one = 1.0, max_zero = 0.0;
      for (std::size_t i = 0; i < nf; ++i) {
        if (pattern[i] < 0) continue;
        if (pattern[i] == 1)
          log_indep += lp[i], min_one = std::min(min_one, p[i]);
        else
          log_indep += lq[i], max_zero = std::max(max_zero, p[i]);
      }
      const double indep = std::exp(log_indep), comono = std::max(0.0, min_one - max_zero);
      for (std::size_t k = 0; k < nr; ++k) {
        const double rho = rho_values_[k];
        const double l =
            k == 0 ? log_indep : std::log(std::max(kTiny, rho * comono + (1.0 - rho) * indep));
        ll[k] += count * l;
      }
    }
  }
  return out;
}

OnsetFit OnsetModel::fit(const std::vector<RunOutcome>& runs, int curve_points) const {
  const Packings data = packings_of(runs);
  const std::vector<double> lp = log_posterior(data);
  const double top = *std::max_element(lp.begin(), lp.end());
  const std::size_t nr = rho_values_.size();
  const auto np = p_values_.size(), non = f_on_values_.size();
  constexpr int kFcritBins = 600, kPBins = 200;
  std::vector<double> m0(np, 0.0), mmax(kPBins + 1, 0.0), mon(kFcritBins + 1, 0.0);
  const double fc_bin = f_max_ / kFcritBins;
  std::vector<double> mfc(kFcritBins + 1, 0.0);
  // A node's f_crit stands for the f_on bin it was computed from: its mass spread evenly over
  // [f_crit - h/2, f_crit + h/2] (h the f_on spacing), so that f_crit is as smooth as f_on.
  const double h_on = f_max_ / static_cast<double>(non - 1);
  auto spread = [&](std::vector<double>& mass, double fc, double w) {
    const double from = std::max(0.0, fc - 0.5 * h_on), to = std::min(f_max_, fc + 0.5 * h_on);
    const auto b0 = static_cast<std::size_t>(std::floor(from / fc_bin));
    const auto b1 =
        std::min<std::size_t>(kFcritBins, static_cast<std::size_t>(std::floor(to / fc_bin)));
    for (std::size_t b = b0; b <= b1; ++b) mass[b] += w / static_cast<double>(b1 - b0 + 1);
  };
  double zero = 0.0, infinite = 0.0, effect = 0.0, rho = 0.0, total = 0.0;
  OnsetFit out;
  std::vector<double> weight(nodes_.size(), 0.0);  // posterior of each curve, rho summed out
  out.probed_f = data.f;
  out.mean_p.assign(data.f.size(), 0.0);
  for (std::size_t j = 0; j < nodes_.size(); ++j) {
    const Node& n = nodes_[j];
    double w = 0.0;
    for (std::size_t k = 0; k < nr; ++k) {
      const double x = std::exp(lp[j * nr + k] - top);
      w += x, rho += x * rho_values_[k];
    }
    weight[j] = w;
    if (w < 1e-300) continue;
    total += w;
    m0[n.i0] += w;
    mmax[static_cast<std::size_t>(std::lround(n.p_end * kPBins))] += w;
    spread(mon, n.f_half, w);
    if (n.p_end - n.p0 >= kEffect - 1e-6) effect += w;
    if (n.f_crit == static_cast<float>(kFcritZero))
      zero += w;
    else if (std::isinf(n.f_crit))
      infinite += w;
    else
      spread(mfc, n.f_crit, w);
    for (std::size_t i = 0; i < data.f.size(); ++i) out.mean_p[i] += w * p_at(n, data.f[i]);
  }
  for (double& v : out.mean_p) v /= total;
  const double h = 1.0 / static_cast<double>(np - 1);
  out.p0 = grid_estimate(m0, 0.0, h, confidence_);
  out.p_max = grid_estimate(mmax, 0.0, 1.0 / kPBins, confidence_);
  out.f_on = grid_estimate(mon, 0.0, fc_bin, confidence_);
  out.p_zero = zero / total, out.p_infinite = infinite / total;
  out.p_finite = std::max(0.0, 1.0 - out.p_zero - out.p_infinite);
  out.p_effect = effect / total;
  out.rho = rho / total;
  // f_crit: the atom at "zero", the finite bins (mass even within a bin), the atom at infinity.
  auto fcrit_quantile = [&](double q) {
    if (q <= out.p_zero) return kFcritZero;
    if (q > 1.0 - out.p_infinite) return kFcritInfinite;
    double cum = out.p_zero;
    for (std::size_t b = 0; b < mfc.size(); ++b) {
      const double next = cum + mfc[b] / total;
      if (next >= q && mfc[b] > 0.0)
        return std::min(f_max_, fc_bin * (static_cast<double>(b) +
                                          std::clamp((q - cum) / (next - cum), 0.0, 1.0)));
      cum = next;
    }
    return f_max_;
  };
  out.f_crit = {fcrit_quantile(0.5), fcrit_quantile(0.5 * (1.0 - confidence_)),
                fcrit_quantile(0.5 * (1.0 + confidence_))};
  out.curve = band_curve(weight, curve_points);
  return out;
}

std::vector<CurvePointP> OnsetModel::band_curve(const std::vector<double>& weight,
                                                int points) const {
  constexpr int kCurveBins = 400;
  std::vector<CurvePointP> out;
  for (int i = 0; i < points; ++i) {
    const double f = f_max_ * i / std::max(1, points - 1);
    std::vector<double> mass(kCurveBins + 1, 0.0);
    for (std::size_t j = 0; j < nodes_.size(); ++j)
      if (weight[j] > 1e-300)
        mass[static_cast<std::size_t>(std::lround(p_at(nodes_[j], f) * kCurveBins))] += weight[j];
    const Estimate e = grid_estimate(mass, 0.0, 1.0 / kCurveBins, confidence_);
    out.push_back({f, e.median, e.lo, e.hi});
  }
  return out;
}

double goodness_of_fit_p(const OnsetFit& fit, const std::vector<RunOutcome>& runs) {
  const Packings data = packings_of(runs);
  const std::size_t nf = data.f.size();
  if (nf == 0) return 1.0;
  std::vector<int> n(nf, 0);
  for (const auto& [pattern, count] : data.patterns)
    for (std::size_t i = 0; i < nf; ++i) n[i] += pattern[i] >= 0 ? count : 0;
  auto deviance = [&](const std::vector<int>& k) {
    double d = 0.0;
    for (std::size_t i = 0; i < nf; ++i) {
      const double p = std::clamp(fit.mean_p[i], 1e-9, 1.0 - 1e-9);
      const double kk = k[i], nn = n[i];
      if (kk > 0) d += kk * std::log(kk / (nn * p));
      if (nn - kk > 0) d += (nn - kk) * std::log((nn - kk) / (nn * (1.0 - p)));
    }
    return 2.0 * d;
  };
  std::vector<int> k(nf, 0);
  for (const auto& [pattern, count] : data.patterns)
    for (std::size_t i = 0; i < nf; ++i) k[i] += pattern[i] == 1 ? count : 0;
  const double observed = deviance(k);
  dem::Random rng(0x676f6f646e657373ULL);  // fixed: the same runs give the same p-value
  constexpr int kDraws = 999;
  int extreme = 0;
  for (int b = 0; b < kDraws; ++b) {
    std::fill(k.begin(), k.end(), 0);
    for (const auto& [pattern, count] : data.patterns)
      for (int c = 0; c < count; ++c) {
        const bool shared = rng.uniform() < fit.rho;
        const double u = rng.uniform();
        for (std::size_t i = 0; i < nf; ++i)
          if (pattern[i] >= 0) k[i] += (shared ? u : rng.uniform()) < fit.mean_p[i] ? 1 : 0;
      }
    if (deviance(k) >= observed - 1e-9) ++extreme;
  }
  return (1.0 + extreme) / (1.0 + kDraws);
}

}  // namespace hopperflow::sweeps
