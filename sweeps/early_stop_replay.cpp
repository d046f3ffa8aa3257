#include "sweeps/early_stop_replay.hpp"

#include <map>
#include <set>
#include <utility>

#include "common/input_error.hpp"
#include "sweeps/cell_search.hpp"

namespace hopperflow::sweeps {
namespace {

// Where the rule stops a stored run of a round (index of the curve point, or none), and whether
// a live run could have stopped it in any count between two points: the most the live rule can
// see in [t_i, t_i+1] is the fraction of t_i at time t_i+1 (the fraction never falls).
struct Verdict {
  std::optional<std::size_t> stop;
  bool could_stop = false;
};

Verdict judge(const std::vector<CurvePoint>& curve, const dem::EarlyStop& e, double t_vib,
              double t_end) {
  Verdict v;
  for (std::size_t i = 0; i < curve.size(); ++i) {
    if (curve[i].t < t_vib) continue;
    if (!v.stop && dem::total_ruled_out(e, curve[i].fraction, curve[i].t, t_end)) v.stop = i;
    const double t_next = i + 1 < curve.size() ? curve[i + 1].t : curve[i].t;
    if (dem::total_ruled_out(e, curve[i].fraction, t_next, t_end)) v.could_stop = true;
  }
  return v;
}

}  // namespace

EarlyStopReplay replay_early_stop(const std::string& db, double margin) {
  const Store store(db, true);
  const nlohmann::json def = store.definition();
  if (def.is_null()) throw InputError("--db", "'" + db + "' holds no hopperflow sweep");
  const SweepSpec spec = sweep_from_json(def, db + ": stored definition:", ".");
  if (spec.mode != Mode::fcrit)
    throw InputError("--db", "'" + db + "' holds a " +
                                 std::string(spec.mode == Mode::grid ? "grid" : "probability") +
                                 " sweep: runs stop early in f_crit sweeps only");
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
    for (std::vector<RunRequest> round = search.next(); complete && !round.empty();
         round = search.next()) {
      const dem::EarlyStop e{search.earlier(), margin, spec.thresholds.total};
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
        const Verdict v = judge(curve, e, t_vib, t_end);
        if (total && v.could_stop)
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
