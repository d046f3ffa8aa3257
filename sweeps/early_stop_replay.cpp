#include "sweeps/early_stop_replay.hpp"

#include <chrono>
#include <map>
#include <set>
#include <utility>

#include "common/format.hpp"
#include "common/input_error.hpp"
#include "dem/hopper.hpp"
#include "sweeps/cell_search.hpp"

namespace hopperflow::sweeps {
namespace {

// Where the rule stops a stored run of a round (index of the curve point, or none), and whether
// a live run could have stopped it in any count between two points with another class than the
// run's at t_end: the most the live rule can see in [t_i, t_i+1] is the fraction of t_i at time
// t_i+1 (the fraction never falls).
struct Verdict {
  std::optional<std::size_t> stop;
  bool could_change = false;
};

// The class a run stopped with `fraction` is given: total or not, and with e.none > 0 none or
// partial (with e.none = 0 every run that is not total is "partial").
FlowClass stopped_class(const dem::EarlyStop& e, double fraction) {
  return classify(fraction, Thresholds{e.none, e.total});
}

Verdict judge(const std::vector<CurvePoint>& curve, const dem::EarlyStop& e, double t_vib,
              double t_end, double final_fraction) {
  Verdict v;
  const FlowClass final_class = stopped_class(e, final_fraction);
  for (std::size_t i = 0; i < curve.size(); ++i) {
    if (curve[i].t < t_vib) continue;
    if (!v.stop && dem::class_decided(e, curve[i].fraction, curve[i].t, t_end)) v.stop = i;
    const double t_next = i + 1 < curve.size() ? curve[i + 1].t : curve[i].t;
    if (dem::class_decided(e, curve[i].fraction, t_next, t_end) &&
        stopped_class(e, curve[i].fraction) != final_class)
      v.could_change = true;
  }
  return v;
}

SweepSpec fcrit_sweep_of(const Store& store, const std::string& db) {
  const nlohmann::json def = store.definition();
  if (def.is_null()) throw InputError("--db", "'" + db + "' holds no hopperflow sweep");
  SweepSpec spec = sweep_from_json(def, db + ": stored definition:", ".");
  if (spec.mode != Mode::fcrit)
    throw InputError("--db", "'" + db + "' holds a " +
                                 std::string(spec.mode == Mode::grid ? "grid" : "probability") +
                                 " sweep: runs stop early in f_crit sweeps only");
  return spec;
}

// The run of `scene` (a cell's) with `seed` at f from its settled fill to t_end, no stop.
template <int Dim>
dem::RunResult full_run(dem::Scene scene, std::uint64_t seed, double f) {
  scene.f = 0.0;
  scene.seed = seed;
  dem::HopperRun<Dim> run(scene);
  run.advance_to(std::min(scene.t_vib, scene.t_end));
  run.set_frequency(f);
  run.advance_to(scene.t_end);
  return run.result();
}

}  // namespace

EarlyStopRerun rerun_stopped(const std::string& db, int sample) {
  const Store store(db, true);
  const SweepSpec spec = fcrit_sweep_of(store, db);
  if (physics_version_of(spec, store.hash()) != dem::kPhysicsVersion)
    throw InputError("--db", "'" + db +
                                 "' holds runs of another physics version than this "
                                 "engine's (" +
                                 std::to_string(dem::kPhysicsVersion) +
                                 "): their reruns would not be the same runs");
  EarlyStopRerun out;
  out.name = spec.name;
  std::vector<StoredRun> stopped;
  for (StoredRun& r : store.runs())
    if (r.stopped_early) stopped.push_back(std::move(r));
  out.stopped = static_cast<int>(stopped.size());
  std::map<int, const Cell*> cells;
  const std::vector<Cell> all = expand(spec);
  for (const Cell& c : all) cells[c.index] = &c;
  const auto start = std::chrono::steady_clock::now();
  const std::size_t n = std::min(stopped.size(), static_cast<std::size_t>(std::max(sample, 0)));
  for (std::size_t k = 0; k < n; ++k) {
    const StoredRun& r = stopped[k * stopped.size() / n];
    const dem::Scene& scene = cells.at(r.cell)->scene;
    const dem::RunResult full =
        scene.dim == 3 ? full_run<3>(scene, r.seed, r.f) : full_run<2>(scene, r.seed, r.f);
    ++out.rerun;
    const std::string what = "run " + std::to_string(r.run_id) + " (cell " +
                             std::to_string(r.cell) + ", f " + format_number(r.f) + " Hz, seed " +
                             std::to_string(r.seed) + ")";
    const FlowClass at_end = classify(full.discharged_fraction, spec.thresholds);
    const bool three_classes = spec.method == FcritMethod::bisection;
    if (at_end == FlowClass::total || (three_classes && r.flow != at_end))
      out.flipped.push_back(what + ": " + std::string(to_string(at_end)) + " at t_end (" +
                            format_number(full.discharged_fraction) + "), stored " +
                            to_string(r.flow));
    const std::vector<CurvePoint> curve = store.curve(r.run_id);
    bool same = curve.size() <= full.curve.size();
    for (std::size_t i = 0; same && i + 1 < curve.size(); ++i)  // the last point is the stop's
      same = curve[i].t == full.curve[i].t && curve[i].fraction == full.curve[i].fraction;
    if (!same) out.diverged.push_back(what);
  }
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

EarlyStopReplay replay_early_stop(const std::string& db, double margin) {
  const Store store(db, true);
  const SweepSpec spec = fcrit_sweep_of(store, db);
  EarlyStopReplay out;
  out.name = spec.name;
  std::map<int, bool> done;
  for (const StoredCell& c : store.cells()) done[c.cell] = c.done;
  for (const Cell& cell : expand(spec)) {
    if (!done.count(cell.index) || !done[cell.index]) {
      if (done.count(cell.index)) ++out.cells_skipped;
      continue;
    }
    const double t_vib = std::min(cell.scene.t_vib, cell.scene.t_end);
    const double t_end = cell.scene.t_end;
    CellSearch search(spec, cell);
    std::set<int> fills;  // replicates whose settled state was simulated
    EarlyStopReplay cell_out;
    bool complete = true;
    for (std::vector<RunRequest> round = search.next(); !round.empty();
         round = complete ? search.next() : std::vector<RunRequest>{}) {
      const dem::EarlyStop e = search.early_stop(margin);
      for (const RunRequest& r : round) {
        const auto run = store.find_run(cell.index, r.f, cell.scene.seed + r.replicate);
        if (!run) {
          complete = false;
          break;
        }
        std::vector<CurvePoint> curve = store.curve(run->run_id);
        const bool ok = run->status == dem::RunStatus::ok;
        const bool total = classify(run->fraction, spec.thresholds) == FlowClass::total;
        const double t_run = curve.empty() ? t_end : curve.back().t;
        ++cell_out.runs;
        if (fills.insert(r.replicate).second) cell_out.simulated += t_vib;
        cell_out.simulated += t_run - t_vib;
        if (ok && !total) ++cell_out.runs_not_total, cell_out.not_total += t_run - t_vib;
        const Verdict v = judge(curve, e, t_vib, t_end, run->fraction);
        if (v.could_change)
          cell_out.changed.push_back("cell " + std::to_string(cell.index) + " f " +
                                     std::to_string(r.f) + " seed " + std::to_string(run->seed));
        if (v.stop && !ok)  // a live run would have stopped before it went wrong
          ++cell_out.status_changed;
        if (v.stop && !total) {
          ++cell_out.stopped;
          cell_out.saved += t_run - curve[*v.stop].t;
          curve.resize(*v.stop + 1);
        }
        search.add(r, run->fraction, run->t90, !ok, curve);
      }
    }
    if (!complete) {
      ++out.cells_skipped;
      continue;
    }
    ++out.cells;
    out.runs += cell_out.runs, out.runs_not_total += cell_out.runs_not_total;
    out.simulated += cell_out.simulated, out.not_total += cell_out.not_total;
    out.stopped += cell_out.stopped, out.saved += cell_out.saved;
    out.status_changed += cell_out.status_changed;
    for (std::string& c : cell_out.changed) out.changed.push_back(std::move(c));
  }
  return out;
}

}  // namespace hopperflow::sweeps
