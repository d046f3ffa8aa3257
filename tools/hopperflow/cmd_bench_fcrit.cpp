// hopperflow bench fcrit: the statistical method on synthetic cells with a known P(total | f)
// (sweeps/synthetic.hpp): coverage of every reported interval and bias of every estimate, per
// generator.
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

std::string coverage_cell(const sweeps::QuantityCoverage& q, int digits) {
  if (q.cells == 0) return "\u2013";
  return fixed(q.coverage(), 3) + " (" + std::to_string(q.cells) + "); bias " +
         fixed(q.bias, digits) + " \u00b1 " + fixed(q.bias_se, digits);
}

int bench_fcrit(const FcritBenchOptions& o) {
  using namespace sweeps;
  std::ostringstream md;
  const StatisticalSettings s;
  md << "## The statistical method on synthetic cells\n\n"
     << "Every generator of `sweeps/synthetic.hpp` (docs/statistics.md), f_max = 150 Hz, a 5 Hz "
        "grid, the default settings (8 seeds a round, level 0.5, 90 %, target f_on to 20 Hz, 64 "
        "runs). "
     << o.cells
     << " cells a generator. Each entry: the share of cells whose 90 % interval holds the true "
        "value (cells counted), and the bias of the median with its standard error; f_on only "
        "where vibration raises P by 0.1 or more, the bias of f_crit only where both are "
        "finite.\n\n"
     << "| generator | P0 | P_max | f_on (Hz) | f_crit (Hz) | class stated, wrong | median runs "
        "| mean rho |\n"
     << "|---|---|---|---|---|---|---|---|\n";
  std::uint64_t seed = 101;
  for (const Generator g : kGenerators) {
    std::fprintf(stderr, "bench fcrit: %s\n", to_string(g));
    const CoverageStudy c = coverage_study(g, o.cells, s, 150.0, 5.0, seed++);
    md << "| " << to_string(g) << " | " << coverage_cell(c.p0, 3) << " | "
       << coverage_cell(c.p_max, 3) << " | " << coverage_cell(c.f_on, 1) << " | "
       << coverage_cell(c.f_crit, 1) << " | " << c.stated << ", " << c.wrong << " | "
       << fixed(c.median_runs, 0) << " | " << fixed(c.mean_rho, 2) << " |\n";
  }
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
      "The statistical method on synthetic cells of six generators with a known P(total | f):\n"
      "coverage of the intervals of P0, P_max, f_on and f_crit, and their bias");
  c->add_option("--cells", o.cells, "Synthetic cells per generator (default 500)")
      ->check(CLI::Range(10, 100000));
  c->add_option("--out", o.out, "Folder for fcrit.md");
  c->callback([&action] { action = [] { return bench_fcrit(o); }; });
}

}  // namespace hopperflow::cli
