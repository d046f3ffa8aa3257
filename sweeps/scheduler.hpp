// Runs the cells of a sweep on a pool of OpenMP threads. A cell's search (grid: one run;
// bisection: one probe at a time; statistical: rounds of replicates) asks for runs; the runs of
// one replicate in a round form a task, and any free thread takes the next task of any cell in
// progress, so the replicates of a round run in parallel and no thread idles while another cell
// has work. Runs already in the database answer without a task (resume). One writer: every
// finished run is committed under one lock, in its own transaction. The runs of a replicate share
// its filled, settled state: simulated once up to t_vib, every frequency continues from a copy.
// Results depend only on each cell's own runs, never on the thread count or the order of tasks.
// f_crit searches stop a run once its total discharge is ruled out by the cell's runs of earlier
// rounds (dem/early_stop.hpp, docs/statistics.md): the same runs whatever finishes first.
#pragma once

#include <atomic>
#include <functional>
#include <string>
#include <vector>

#include "sweeps/store.hpp"
#include "sweeps/sweep_spec.hpp"

namespace hopperflow::sweeps {

struct SweepOptions {
  int threads = 1;
  // f_crit modes: a run stops once even this many times the fastest discharge of the cell's
  // earlier rounds could not make it total by t_end; 0: every run goes on to t_end.
  double early_stop_margin = 2.0;
  std::string code_version = "unknown";
  // Called after every finished run (from a worker, under the writer lock).
  std::function<void(int runs_done, int runs_estimated, int cells_done, int cells_total)>
      on_progress;
};

struct SweepSummary {
  int cells_total = 0;
  int cells_done = 0;           // settled, including those done before this invocation
  int runs_new = 0;             // simulated now
  int runs_reused = 0;          // found in the database (resume)
  double seconds = 0.0;         // wall time of this invocation
  double shared_seconds = 0.0;  // simulation time (wall) of the checkpoints shared between probes
  double saved_seconds = 0.0;   // wall time the shared checkpoints saved: (probes - 1) x checkpoint
  int runs_stopped_early = 0;   // of runs_new: total ruled out before t_end
  double early_stop_seconds = 0.0;  // simulation time (s) those runs did not simulate
  bool interrupted = false;
};

// stop: set to non-zero (e.g. by SIGINT) to finish the runs in flight and return.
SweepSummary run_sweep(const SweepSpec& spec, const std::vector<Cell>& cells, Store& store,
                       const SweepOptions& options, const std::atomic<int>& stop);

}  // namespace hopperflow::sweeps
