// hopperflow bench fcrit: the statistical f_crit on synthetic cells with a known P(total | f)
// (sweeps/synthetic.hpp): coverage of the interval, bias of the estimate, and the runs the
// adaptive search needs against plain grids of frequencies x replicates for the same width.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "command.hpp"
#include "common/input_error.hpp"
#include "sweeps/synthetic.hpp"

namespace hopperflow::cli {
namespace {

struct FcritBenchOptions {
  int cells = 500;
  std::string out;
};

int bench_fcrit(const FcritBenchOptions& o) {
  using namespace sweeps;
  std::ostringstream md;
  md << "## The statistical f_crit on synthetic cells\n\n"
     << "P(total | f) = 1 / (1 + exp(-(f - f_c) / s)), f_c uniform in [20, 130] Hz, s log-uniform "
        "in "
        "[0.5, 75] Hz (the prior's range), f_max = 150 Hz, a 5 Hz grid. `packing` is the share of "
        "each "
        "run decided by its replicate's latent threshold (1: a packing flows exactly above its own "
        "critical frequency) instead of a fresh draw. "
     << o.cells << " cells per row.\n\n"
     << "| settings | packing | coverage | bias (Hz) | sd (Hz) | median runs | mean design effect "
        "|\n"
     << "|---|---|---|---|---|---|---|\n";
  struct Row {
    const char* name;
    StatisticalSettings s;
    double packing;
  };
  StatisticalSettings base, other, narrow;
  other.level = 0.75, other.confidence = 0.8, other.ci_width = 25.0;
  narrow.ci_width = 8.0, narrow.max_runs = 160;  // many frequencies per packing
  const Row rows[] = {{"level 0.5, 90 %, width 20 Hz, 8 seeds", base, 0.0},
                      {"level 0.5, 90 %, width 20 Hz, 8 seeds", base, 0.5},
                      {"level 0.5, 90 %, width 20 Hz, 8 seeds", base, 1.0},
                      {"level 0.75, 80 %, width 25 Hz, 8 seeds", other, 0.0},
                      {"level 0.5, 90 %, width 8 Hz, 8 seeds, 160 runs", narrow, 0.0},
                      {"level 0.5, 90 %, width 8 Hz, 8 seeds, 160 runs", narrow, 1.0}};
  std::uint64_t seed = 101;
  for (const Row& r : rows) {
    std::fprintf(stderr, "bench fcrit: coverage, %s, packing %.1f\n", r.name, r.packing);
    const CoverageStudy c = coverage_study(o.cells, r.packing, r.s, 150.0, 5.0, seed++);
    md << "| " << r.name << " | " << fixed(r.packing, 1) << " | " << fixed(c.coverage, 3) << " | "
       << fixed(c.bias, 2) << " ± " << fixed(c.bias_se, 2) << " | " << fixed(c.sd, 1) << " | "
       << fixed(c.median_runs, 0) << " | " << fixed(c.mean_design_effect, 2) << " |\n";
  }
  const int design_cells = std::max(20, o.cells / 2);
  md << "\n### Runs for an interval of 20 Hz: adaptive against grids\n\n"
     << design_cells
     << " cells (independent runs), 8 seeds per round for the adaptive search (budget "
     << "16 rounds); `reached` = share of cells whose 90 % interval, within [0, 150] Hz, is at "
        "most 20 Hz wide.\n\n"
     << "| design | runs per cell (median) | mean | reached | coverage | median width (Hz) |\n"
     << "|---|---|---|---|---|---|\n";
  std::fprintf(stderr, "bench fcrit: designs\n");
  for (const DesignRow& d : compare_designs(design_cells, 0.0, base, 150.0, 5.0, 202))
    md << "| " << d.design << " | " << fixed(d.runs_per_cell, 0) << " | " << fixed(d.mean_runs, 0)
       << " | " << fixed(d.reached, 2) << " | " << fixed(d.coverage, 2) << " | "
       << fixed(d.median_width, 1) << " |\n";
  md << "\n";
  std::cout << md.str();
  if (!o.out.empty()) {
    make_out_dir(o.out);
    const std::string path = (std::filesystem::path(o.out) / "fcrit.md").string();
    write_file(path, md.str());
  }
  return 0;
}

}  // namespace

void add_bench_fcrit_command(CLI::App& bench, Action& action) {
  static FcritBenchOptions o;
  CLI::App* c = bench.add_subcommand(
      "fcrit",
      "The statistical f_crit on synthetic cells with a known P(total | f): coverage of the\n"
      "interval, bias, and runs of the adaptive search against grids x replicates (about 2 min)");
  c->add_option("--cells", o.cells, "Synthetic cells per coverage row (default 500)")
      ->check(CLI::Range(10, 100000));
  c->add_option("--out", o.out, "Folder for fcrit.md");
  c->callback([&action] { action = [] { return bench_fcrit(o); }; });
}

}  // namespace hopperflow::cli
