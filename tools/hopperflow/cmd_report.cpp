// hopperflow report: one self-contained HTML page of sweep databases (docs/report.md).
#include <cstdio>

#include "command.hpp"
#include "common/input_error.hpp"
#include "sweeps/report.hpp"

namespace hopperflow::cli {

void add_report_command(CLI::App& app, Action& action) {
  static sweeps::ReportOptions options;
  CLI::App* cmd = app.add_subcommand(
      "report",
      "Write OUT/index.html: one self-contained page (works offline) of sweep databases, side by\n"
      "side: the definition, code version, progress and run time, the f_crit matrix coloured by\n"
      "P(total) or class beside the stress-arc prediction and the paper's value; click a cell for\n"
      "its P(total | f) with the band and the runs as points, its runs and their discharge "
      "curves.\n"
      "Read-only: works on a database a sweep is writing (the page says what is pending).");
  cmd->add_option("--db", options.dbs,
                  "Sweep database; repeat (or list several) for a page of several")
      ->required()
      ->expected(1, -1);
  cmd->add_option("--out", options.out, "Folder to write index.html into (created if missing)")
      ->required();
  cmd->add_option(
         "--refresh", options.refresh,
         "Make the page reload itself every SECONDS (for a running sweep: rerun report to\n"
         "update the file, e.g. from `watch`); default: never")
      ->check(CLI::PositiveNumber);
  cmd->add_option(
         "--runs", options.run_dirs,
         "Folders written by `run --out` (or folders holding such folders): their snapshots,\n"
         "VTK and CSV files are linked from the runs they reproduce (same cell, f and seed)")
      ->expected(1, -1);
  cmd->callback([&action] {
    action = [] {
      make_out_dir(options.out);
      const std::string page = sweeps::write_report(options);
      std::fprintf(stderr, "report: %s\n", page.c_str());
      return 0;
    };
  });
}

}  // namespace hopperflow::cli
