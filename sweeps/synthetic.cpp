#include "sweeps/synthetic.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include "common/median.hpp"

namespace hopperflow::sweeps {
namespace {

// One run of replicate r at f: a draw, or the replicate's latent threshold (packing).
class Outcomes {
 public:
  Outcomes(const SyntheticCell& cell, dem::Random& rng) : cell_(cell), rng_(rng) {}
  bool total(double f, int replicate) {
    if (!latent_.count(replicate)) latent_[replicate] = rng_.uniform();
    const double u = rng_.uniform() < cell_.packing_effect ? latent_[replicate] : rng_.uniform();
    return u < cell_.p(f);
  }

 private:
  const SyntheticCell& cell_;
  dem::Random& rng_;
  std::map<int, double> latent_;
};

}  // namespace

double SyntheticCell::p(double f) const {
  return 1.0 / (1.0 + std::exp(-(f - f_c) / s));
}
double SyntheticCell::fcrit(double level) const {
  return f_c + s * std::log(level / (1.0 - level));
}

SyntheticCell draw_cell(dem::Random& rng, double f_max, double packing_effect) {
  SyntheticCell c;
  c.f_c = rng.uniform(0.13 * f_max, 0.87 * f_max);
  c.s = std::exp(rng.uniform(std::log(f_max / 300.0), std::log(f_max / 2.0)));  // the prior's range
  c.packing_effect = packing_effect;
  return c;
}

StatisticalResult run_adaptive(const SyntheticCell& cell, const StatisticalSettings& s,
                               double f_max, double step, dem::Random& rng) {
  Outcomes outcomes(cell, rng);
  StatisticalSearch search(s, f_max, step);
  for (std::vector<RunRequest> round = search.next(); !round.empty(); round = search.next())
    for (const RunRequest& r : round) search.add(r, outcomes.total(r.f, r.replicate), false);
  return search.result();
}

StatisticalResult run_grid(const SyntheticCell& cell, const StatisticalSettings& s, double f_max,
                           double spacing, int replicates, dem::Random& rng) {
  Outcomes outcomes(cell, rng);
  std::vector<double> fs;
  for (int i = 0; i * spacing < f_max - 1e-9; ++i) fs.push_back(i * spacing);
  fs.push_back(f_max);
  std::vector<RunOutcome> runs;
  for (const double f : fs)
    for (int r = 0; r < replicates; ++r) runs.push_back({{f, r}, outcomes.total(f, r), false, {}});
  StatisticalResult out;
  const LogisticPosterior post = fit_runs(runs, f_max, s.level, &out.design_effect);
  const LogisticPosterior::Interval ci = post.fcrit(s.confidence);
  out.estimate = ci.median, out.lo = ci.lo, out.hi = ci.hi;
  out.runs = static_cast<int>(fs.size()) * replicates;
  return out;
}

CoverageStudy coverage_study(int cells, double packing_effect, const StatisticalSettings& s,
                             double f_max, double step, std::uint64_t seed) {
  dem::Random rng(seed);
  CoverageStudy out;
  out.cells = cells;
  double sum = 0.0, sum2 = 0.0, de = 0.0;
  int covered = 0;
  std::vector<double> runs;
  for (int k = 0; k < cells; ++k) {
    const SyntheticCell cell = draw_cell(rng, f_max, packing_effect);
    const StatisticalResult r = run_adaptive(cell, s, f_max, step, rng);
    const double truth = cell.fcrit(s.level), err = r.estimate - truth;
    covered += r.lo <= truth && truth <= r.hi ? 1 : 0;
    sum += err, sum2 += err * err, de += r.design_effect;
    runs.push_back(r.runs);
  }
  out.coverage = static_cast<double>(covered) / cells;
  out.bias = sum / cells;
  out.sd = std::sqrt(std::max(0.0, sum2 / cells - out.bias * out.bias));
  out.bias_se = out.sd / std::sqrt(static_cast<double>(cells));
  out.median_runs = median_of(runs);
  out.mean_design_effect = de / cells;
  return out;
}

std::vector<DesignRow> compare_designs(int cells, double packing_effect,
                                       const StatisticalSettings& s, double f_max, double step,
                                       std::uint64_t seed) {
  dem::Random draw(seed);
  std::vector<SyntheticCell> truth;
  truth.reserve(static_cast<std::size_t>(std::max(cells, 0)));
  for (int k = 0; k < cells; ++k) truth.push_back(draw_cell(draw, f_max, packing_effect));
  auto summarise = [&](const std::string& name, const std::vector<StatisticalResult>& results) {
    DesignRow row;
    row.design = name;
    std::vector<double> runs, widths;
    int reached = 0, covered = 0;
    for (std::size_t k = 0; k < results.size(); ++k) {
      const StatisticalResult& r = results[k];
      const double w = clipped_width(r.lo, r.hi, f_max), t = truth[k].fcrit(s.level);
      runs.push_back(r.runs), widths.push_back(w);
      reached += w <= s.ci_width ? 1 : 0;
      covered += r.lo <= t && t <= r.hi ? 1 : 0;
    }
    row.runs_per_cell = median_of(runs);
    double total_runs = 0.0;
    for (const double r : runs) total_runs += r;
    row.mean_runs = total_runs / static_cast<double>(runs.size());
    row.reached = static_cast<double>(reached) / cells;
    row.coverage = static_cast<double>(covered) / cells;
    row.median_width = median_of(widths);
    return row;
  };
  std::vector<DesignRow> out;
  {
    StatisticalSettings a = s;
    a.max_runs = 16 * s.replicates;
    dem::Random rng(seed + 1);
    std::vector<StatisticalResult> results;
    results.reserve(truth.size());
    for (const SyntheticCell& c : truth) results.push_back(run_adaptive(c, a, f_max, step, rng));
    out.push_back(summarise("adaptive", results));
  }
  for (const double divisions : {15.0, 7.5, 5.0})
    for (const int replicates : {2, 4, 8, 16}) {
      dem::Random rng(seed + 2);
      std::vector<StatisticalResult> results;
      results.reserve(truth.size());
      const double spacing = f_max / divisions;
      for (const SyntheticCell& c : truth)
        results.push_back(run_grid(c, s, f_max, spacing, replicates, rng));
      char name[64];
      std::snprintf(name, sizeof name, "grid %g Hz x %d", spacing, replicates);
      out.push_back(summarise(name, results));
    }
  return out;
}

}  // namespace hopperflow::sweeps
