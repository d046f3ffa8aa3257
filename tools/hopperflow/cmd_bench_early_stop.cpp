// hopperflow bench early-stop: the early stop of runs whose total discharge is ruled out,
// replayed on finished f_crit databases (sweeps/early_stop_replay.hpp): how much of each sweep
// went into runs that did not discharge totally, what the stop saves, and the runs whose class
// it would have changed (none may).
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "command.hpp"
#include "common/input_error.hpp"
#include "sweeps/early_stop_replay.hpp"

namespace hopperflow::cli {
namespace {

struct EarlyStopBenchOptions {
  std::vector<std::string> dbs;
  std::vector<double> margins{1.0, 2.0};
  int rerun = 0;
  std::string out;
};

std::string percent(double part, double whole) {
  return whole > 0.0 ? fixed(100.0 * part / whole, 1) + " %" : std::string("-");
}

// The stored early stops against full-length reruns; returns the number of reruns that flipped
// class or left the stored path.
int rerun_section(const EarlyStopBenchOptions& o, std::ostringstream& md) {
  md << "## Stored early stops against their full-length reruns\n\n"
     << "An even sample of the runs each sweep stopped early, simulated again to t_end without "
        "the stop. `flipped`: reruns that discharged totally (the stop changed their class); "
        "`diverged`: reruns whose curve up to the stop is not the stored one. Both must be 0.\n\n"
     << "| sweep | stopped | rerun | flipped | diverged | seconds |\n|---|---|---|---|---|---|\n";
  int bad = 0;
  for (const std::string& db : o.dbs) {
    std::fprintf(stderr, "bench early-stop: %s, rerunning up to %d stopped runs\n", db.c_str(),
                 o.rerun);
    const sweeps::EarlyStopRerun r = sweeps::rerun_stopped(db, o.rerun);
    md << "| " << std::filesystem::path(db).filename().string() << " | " << r.stopped << " | "
       << r.rerun << " | " << r.flipped.size() << " | " << r.diverged.size() << " | "
       << fixed(r.seconds, 0) << " |\n";
    for (const std::string& c : r.flipped) std::fprintf(stderr, "  flipped: %s\n", c.c_str());
    for (const std::string& c : r.diverged) std::fprintf(stderr, "  diverged: %s\n", c.c_str());
    bad += static_cast<int>(r.flipped.size() + r.diverged.size());
  }
  md << "\n";
  return bad;
}

int bench_early_stop(const EarlyStopBenchOptions& o) {
  for (const double m : o.margins)
    if (!(m >= 1.0)) throw InputError("--margins", "every margin must be >= 1");
  std::ostringstream md;
  md << "## Runs stopped once total discharge is ruled out, replayed on stored sweeps\n\n"
     << "`not total`: share of the sweep's simulated time (settled fills once) in the vibrated "
        "part of runs that did not discharge totally. `saved`: share the stop saves at the "
        "margin. `changed`: total runs it could have stopped (must be 0); `unstable kept`: "
        "unstable or escaped runs it would stop first (recorded ok and not total).\n\n"
     << "| sweep | cells | runs | not total | margin | runs stopped | saved | changed | "
        "unstable kept |\n"
     << "|---|---|---|---|---|---|---|---|---|\n";
  int changed = 0;
  for (const std::string& db : o.dbs)
    for (const double m : o.margins) {
      std::fprintf(stderr, "bench early-stop: %s, margin %g\n", db.c_str(), m);
      const sweeps::EarlyStopReplay r = sweeps::replay_early_stop(db, m);
      md << "| " << std::filesystem::path(db).filename().string() << " | " << r.cells;
      if (r.cells_skipped > 0) md << " (+" << r.cells_skipped << " unfinished)";
      md << " | " << r.runs << " | " << percent(r.not_total, r.simulated) << " ("
         << r.runs_not_total << " runs) | " << fixed(m, 1) << " | " << r.stopped << " | "
         << percent(r.saved, r.simulated) << " | " << r.changed.size() << " | " << r.status_changed
         << " |\n";
      for (const std::string& c : r.changed) std::fprintf(stderr, "  changed: %s\n", c.c_str());
      changed += static_cast<int>(r.changed.size());
    }
  md << "\n";
  if (o.rerun > 0) changed += rerun_section(o, md);
  std::cout << md.str();
  if (!o.out.empty()) {
    make_out_dir(o.out);
    write_file((std::filesystem::path(o.out) / "early-stop.md").string(), md.str());
  }
  return changed == 0 ? 0 : 1;
}

}  // namespace

void add_bench_early_stop_command(CLI::App& bench, Action& action) {
  static EarlyStopBenchOptions o;
  CLI::App* c = bench.add_subcommand(
      "early-stop",
      "The early stop of runs whose total discharge is ruled out (sweep --early-stop), replayed\n"
      "on finished f_crit databases: the share of each sweep in runs that did not discharge\n"
      "totally, what the stop saves, and any run whose class it would change (exit 1 if any;\n"
      "seconds). With --rerun N, also N of the runs each database stored as stopped early are\n"
      "simulated again to t_end (minutes): none may discharge totally");
  c->add_option("DB", o.dbs, "f_crit sweep databases, e.g. results/table4-2d.sqlite")
      ->required()
      ->check(CLI::ExistingFile);
  c->add_option("--margins", o.margins, "Margins to replay (default 1 2)");
  c->add_option("--rerun", o.rerun,
                "Rerun this many of each database's stopped runs in full (default 0: none)")
      ->check(CLI::NonNegativeNumber);
  c->add_option("--out", o.out, "Folder for early-stop.md");
  c->callback([&action] { action = [] { return bench_early_stop(o); }; });
}

}  // namespace hopperflow::cli
