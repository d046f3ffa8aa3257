#include "sweeps/groundtruth.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <utility>

#include "common/input_error.hpp"
#include "sweeps/collapse.hpp"
#include "sweeps/store.hpp"

namespace hopperflow::sweeps {
namespace {

// The stored runs by (f, seed), and the grid they make.
struct Dense {
  // By (f / step, seed); replicate = seed - first seed.
  std::map<std::pair<long, std::uint64_t>, RunOutcome> runs;
  std::vector<double> f;  // increasing, f[0] = 0
  std::uint64_t first_seed = 0;
  int seeds = 0;
};

Dense dense_of(const std::string& db) {
  const Store store(db, true);
  const nlohmann::json def = store.definition();
  if (def.is_null()) throw InputError("DB", "'" + db + "' holds no hopperflow sweep");
  const SweepSpec spec = sweep_from_json(def, db + ": stored definition:", ".");
  if (spec.mode != Mode::probability)
    throw InputError("DB", "'" + db + "' holds no probability sweep: a ground truth is one");
  std::set<double> fs;
  std::set<std::uint64_t> seeds;
  std::set<int> cells;
  std::vector<StoredRun> stored = store.runs();
  for (const StoredRun& r : stored) fs.insert(r.f), seeds.insert(r.seed), cells.insert(r.cell);
  if (fs.size() < 3 || *fs.begin() != 0.0)
    throw InputError("DB", "'" + db + "': the frequencies must start at 0 Hz, three or more");
  Dense d;
  d.f.assign(fs.begin(), fs.end());
  const double step = d.f[1] - d.f[0];
  for (std::size_t i = 1; i < d.f.size(); ++i)
    if (std::abs(d.f[i] - d.f[i - 1] - step) > 1e-9 * step)
      throw InputError("DB", "'" + db + "': the frequencies must be evenly spaced");
  if (cells.size() != d.f.size())
    throw InputError("DB", "'" + db + "': one cell (B, h) at every frequency, no other axis");
  d.first_seed = *seeds.begin();
  d.seeds = static_cast<int>(seeds.size());
  for (const StoredRun& r : stored) {
    const int replicate = static_cast<int>(r.seed - d.first_seed);
    std::optional<double> t90;  // the search's "c" flag only: not part of the check
    d.runs[{std::lround(r.f / step), r.seed}] = {
        {r.f, replicate}, r.flow == FlowClass::total, r.status != dem::RunStatus::ok, t90};
  }
  if (d.runs.size() != d.f.size() * seeds.size())
    throw InputError("DB", "'" + db + "': every seed must be run at every frequency (" +
                               std::to_string(d.runs.size()) + " runs of " +
                               std::to_string(d.f.size() * seeds.size()) + ")");
  return d;
}

DenseValues values_of(const Dense& d, double level) {
  DenseValues v;
  v.seeds = d.seeds, v.frequencies = static_cast<int>(d.f.size());
  std::vector<std::pair<double, bool>> points;
  std::map<double, std::pair<int, int>> kn;
  for (const auto& [key, r] : d.runs) {
    if (r.unstable) continue;
    points.emplace_back(r.request.f, r.total);
    auto& [k, n] = kn[r.request.f];
    k += r.total ? 1 : 0, ++n;
  }
  auto share = [&](double f) {
    const auto& [k, n] = kn[f];
    return n > 0 ? static_cast<double>(k) / n : 0.0;
  };
  v.p0 = share(0.0), v.p_max = share(d.f.back());
  const IsotonicFit fit = isotonic(points);
  // The first f where the isotonic fit, linear between grid points, reaches p.
  auto crossing = [&](double p) {
    for (std::size_t i = 1; i < fit.x.size(); ++i)
      if (fit.p[i] >= p) {
        const double a = fit.p[i - 1], b = fit.p[i];
        return b > a ? fit.x[i - 1] + (p - a) / (b - a) * (fit.x[i] - fit.x[i - 1]) : fit.x[i];
      }
    return kFcritInfinite;
  };
  v.has_onset = v.p_max - v.p0 >= kEffect;
  if (v.has_onset) v.f_on = std::min(crossing(0.5 * (v.p0 + v.p_max)), d.f.back());
  v.f_crit = v.p0 >= level ? kFcritZero : v.p_max < level ? kFcritInfinite : crossing(level);
  return v;
}

bool holds(const Estimate& e, double value) {
  return e.lo - 1e-9 <= value && value <= e.hi + 1e-9;
}

}  // namespace

GroundTruthCoverage groundtruth_coverage(const std::string& db, const StatisticalSettings& s,
                                         int block) {
  if (block < 1) throw InputError("--block", "must be 1 or more seeds");
  const Dense d = dense_of(db);
  if (d.seeds < block)
    throw InputError("--block",
                     "larger than the " + std::to_string(d.seeds) + " seeds of '" + db + "'");
  GroundTruthCoverage out;
  out.name = db;
  out.dense = values_of(d, s.level);
  const double f_max = d.f.back(), step = d.f[1];
  for (int b = 0; (b + 1) * block <= d.seeds; ++b) {
    BlockCheck c;
    c.first_seed = static_cast<int>(d.first_seed) + b * block;
    StatisticalSearch search(s, f_max, step);
    std::vector<RunOutcome> answered;
    for (std::vector<RunRequest> round = search.next(); !round.empty(); round = search.next()) {
      for (const RunRequest& r : round) {
        const auto it =
            d.runs.find({std::lround(r.f / step),
                         d.first_seed + static_cast<std::uint64_t>(b * block + r.replicate)});
        if (r.replicate >= block || it == d.runs.end()) {
          c.out_of_seeds = true;
          continue;
        }
        RunOutcome o = it->second;
        o.request.replicate = r.replicate;
        answered.push_back(o);
        if (!c.out_of_seeds) search.add(r, o.total, o.unstable);
      }
      if (c.out_of_seeds) break;  // the search would ask for runs the block does not have
    }
    c.result = c.out_of_seeds ? evaluate_runs(answered, s, f_max, step) : search.result();
    c.p0 = holds(c.result.p0, out.dense.p0);
    c.p_max = holds(c.result.p_max, out.dense.p_max);
    c.f_on = out.dense.has_onset && holds(c.result.f_on, out.dense.f_on);
    c.f_crit = holds(c.result.f_crit, out.dense.f_crit);
    out.intervals += out.dense.has_onset ? 4 : 3;
    out.covered += c.p0 + c.p_max + c.f_on + c.f_crit;
    out.blocks.push_back(std::move(c));
  }
  return out;
}

}  // namespace hopperflow::sweeps
