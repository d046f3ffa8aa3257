// The early stop (dem/early_stop.hpp) replayed on a finished f_crit database: every cell's search
// is driven again through its stored runs (CellSearch, as a resumed sweep would), each run's
// stored curve is checked against the bound of the cell's earlier rounds, and what the stop
// would have saved and whether it would have changed any run's class is counted. A stopped run's
// curve is cut where it stops before it joins the bound, as in a live sweep (to the curve's 1 ms
// sampling). `hopperflow bench early-stop` prints it (docs/statistics.md).
#pragma once

#include <string>
#include <vector>

namespace hopperflow::sweeps {

struct EarlyStopReplay {
  std::string name;                  // the sweep's
  int cells = 0;                     // settled cells replayed
  int cells_skipped = 0;             // pending, or missing a run the search asks for
  int runs = 0;                      // runs the searches asked for
  int runs_not_total = 0;            // ran to t_end without a total discharge (ok status)
  double simulated = 0.0;            // s: the sweep's simulation, settled fills counted once
  double not_total = 0.0;            // s: of it, the vibrated part of runs that were not total
  int stopped = 0;                   // runs the rule stops
  double saved = 0.0;                // s of simulation those stops save
  std::vector<std::string> changed;  // runs it could have stopped before their class was known
  int status_changed = 0;  // unstable or escaped runs it stops before they went wrong: a live
                           // sweep records them ok and not total, and counts them in the fit
};

// margin: as SweepOptions::early_stop_margin (> 0). Throws InputError for a database that holds
// no f_crit sweep.
EarlyStopReplay replay_early_stop(const std::string& db, double margin);

// The stored runs a live sweep stopped early, checked against their full-length reruns: each
// run of the sample is simulated again from its settled fill to t_end without the stop.
struct EarlyStopRerun {
  std::string name;
  int stopped = 0;  // runs stored as stopped early
  int rerun = 0;    // of them, rerun (an even sample over run ids)
  // Reruns whose class at t_end is not the stored one (total where the stop recorded not total;
  // in a bisection also partial against none), and those whose path up to the stop differs from
  // the stored curve. Both must be empty.
  std::vector<std::string> flipped, diverged;
  double seconds = 0.0;  // wall time of the reruns
};

// sample: how many of the stopped runs to rerun (all if fewer). Throws InputError for a
// database that holds no f_crit sweep or whose runs another physics version made.
EarlyStopRerun rerun_stopped(const std::string& db, int sample);

}  // namespace hopperflow::sweeps
