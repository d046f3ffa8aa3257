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
  std::string out;
};

std::string percent(double part, double whole) {
  return whole > 0.0 ? fixed(100.0 * part / whole, 1) + " %" : std::string("-");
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
      "seconds)");
  c->add_option("DB", o.dbs, "f_crit sweep databases, e.g. results/table4-2d.sqlite")
      ->required()
      ->check(CLI::ExistingFile);
  c->add_option("--margins", o.margins, "Margins to replay (default 1 2)");
  c->add_option("--out", o.out, "Folder for early-stop.md");
  c->callback([&action] { action = [] { return bench_early_stop(o); }; });
}

}  // namespace hopperflow::cli
