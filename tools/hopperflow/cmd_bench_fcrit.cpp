// hopperflow bench fcrit: the statistical method on synthetic cells with a known P(total | f)
// (sweeps/synthetic.hpp): coverage of every reported interval and bias of every estimate, per
// generator. hopperflow bench groundtruth: the same method on blocks of seeds of a DEM ground
// truth (sweeps/groundtruth.hpp), against the values of its dense grid.
#include <atomic>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <thread>
#include <vector>

#include "command.hpp"
#include "common/input_error.hpp"
#include "sweeps/groundtruth.hpp"
#include "sweeps/synthetic.hpp"

namespace hopperflow::cli {
namespace {

struct FcritBenchOptions {
  int cells = 500;
  int threads = 1;
  std::string out;
};

std::string coverage_cell(const sweeps::QuantityCoverage& q, int digits) {
  if (q.cells + q.at_bound == 0) return "\u2013";
  std::string out = q.cells > 0 ? fixed(q.coverage(), 3) + " (" + std::to_string(q.cells) + ")"
                                : std::string("\u2013");
  if (q.at_bound > 0)
    out += "; at a bound " + std::to_string(q.at_bound_covered) + "/" + std::to_string(q.at_bound);
  if (q.stated > 0)
    out += "; bias " + fixed(q.bias, digits) + " \u00b1 " + fixed(q.bias_se, digits) + " (" +
           std::to_string(q.stated) + ")";
  return out;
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
        "value (cells counted), over the cells whose truth lies inside the range; apart, the "
        "cells whose truth is at a bound (P0 or P_max within 0.05 of 0 or 1, f_crit 0 or "
        "\u221e) and how many of their intervals reach it; the bias of the median with its "
        "standard error over the cells where the tool states the value as a number (f_on where "
        "the effect is decided and probed, f_crit where its class is decided finite; cells "
        "counted). f_on only where vibration raises P by 0.1 or more.\n\n"
     << "| generator | P0 | P_max | f_on (Hz) | f_crit (Hz) | class stated, wrong | median runs "
        "| mean rho |\n"
     << "|---|---|---|---|---|---|---|---|\n";
  // Each generator its own seed, so the numbers do not depend on the thread count.
  const std::size_t n = std::size(kGenerators);
  std::vector<CoverageStudy> studies(n);
  std::atomic<std::size_t> next{0};
  auto work = [&] {
    for (std::size_t i = next++; i < n; i = next++) {
      std::fprintf(stderr, "bench fcrit: %s\n", to_string(kGenerators[i]));
      studies[i] = coverage_study(kGenerators[i], o.cells, s, 150.0, 5.0, 101 + i);
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < o.threads; ++t) pool.emplace_back(work);
  work();
  for (std::thread& t : pool) t.join();
  for (std::size_t i = 0; i < n; ++i) {
    const Generator g = kGenerators[i];
    const CoverageStudy& c = studies[i];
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

struct GroundTruthBenchOptions {
  std::vector<std::string> dbs;
  int block = 8;
  std::string out;
};

std::string hz_text(double f) {
  if (f == sweeps::kFcritZero) return "0 (unvibrated)";
  if (std::isinf(f)) return "\u221e";
  return fixed(f, 1);
}

int bench_groundtruth(const GroundTruthBenchOptions& o) {
  using namespace sweeps;
  const StatisticalSettings s;
  std::ostringstream md;
  md << "## The statistical method on a DEM ground truth\n\n"
     << "The adaptive search (default settings: 8 seeds a round, level 0.5, 90 %, target f_on to "
        "20 Hz, 64 runs) on disjoint blocks of "
     << o.block
     << " seeds of each dense grid, answered from its stored runs, its step the grid's; a block "
        "that asks for more seeds at a frequency than it has ends there, with the intervals of "
        "the runs it has. The dense values: P0 and P_max the shares of total runs at 0 Hz and "
        "at the top of the grid, f_on and f_crit the crossings of the isotonic fit of every "
        "run. Each entry: the block's 90 % interval and whether it holds the dense value.\n\n";
  int intervals = 0, covered = 0;
  for (const std::string& db : o.dbs) {
    std::fprintf(stderr, "bench groundtruth: %s\n", db.c_str());
    const GroundTruthCoverage g = groundtruth_coverage(db, s, o.block);
    const DenseValues& v = g.dense;
    md << "### " << std::filesystem::path(db).filename().string() << "\n\n"
       << "Dense grid: " << v.seeds << " seeds \u00d7 " << v.frequencies << " frequencies; P0 "
       << fixed(v.p0, 2) << ", P_max " << fixed(v.p_max, 2) << ", f_on "
       << (v.has_onset ? fixed(v.f_on, 1) + " Hz" : std::string("none")) << ", f_crit "
       << hz_text(v.f_crit) << (std::isfinite(v.f_crit) && v.f_crit >= 0 ? " Hz" : "") << ".\n\n"
       << "| seeds | runs | P0 | P_max | f_on (Hz) | f_crit (Hz) | the block's f_crit |\n"
       << "|---|---|---|---|---|---|---|\n";
    for (const BlockCheck& c : g.blocks) {
      const StatisticalResult& r = c.result;
      md << "| " << c.first_seed << "\u2013" << c.first_seed + o.block - 1 << " | " << r.runs
         << (c.out_of_seeds ? " (out of seeds)" : "") << " | "
         << "[" << fixed(r.p0.lo, 2) << "\u2013" << fixed(r.p0.hi, 2) << "] "
         << (c.p0 ? "yes" : "no") << " | [" << fixed(r.p_max.lo, 2) << "\u2013"
         << fixed(r.p_max.hi, 2) << "] " << (c.p_max ? "yes" : "no") << " | "
         << (v.has_onset ? "[" + fixed(r.f_on.lo, 1) + "\u2013" + fixed(r.f_on.hi, 1) + "] " +
                               (c.f_on ? "yes" : "no")
                         : std::string("\u2013"))
         << " | [" << hz_text(r.f_crit.lo) << "\u2013" << hz_text(r.f_crit.hi) << "] "
         << (c.f_crit ? "yes" : "no") << " | " << r.text(150.0) << " |\n";
    }
    md << "\n";
    intervals += g.intervals, covered += g.covered;
  }
  const BinomialEstimate rate = clopper_pearson(covered, intervals, 0.9);
  md << "Coverage over every block and quantity: " << covered << " of " << intervals << " = "
     << fixed(rate.p, 2) << " [90 % interval " << fixed(rate.lo, 2) << "\u2013" << fixed(rate.hi, 2)
     << "] (stated: 0.90).\n\n";
  std::cout << md.str();
  if (!o.out.empty()) {
    make_out_dir(o.out);
    write_file((std::filesystem::path(o.out) / "groundtruth.md").string(), md.str());
  }
  return 0;
}

}  // namespace

void add_bench_groundtruth_command(CLI::App& bench, Action& action) {
  static GroundTruthBenchOptions o;
  CLI::App* c = bench.add_subcommand(
      "groundtruth",
      "The statistical method on a DEM ground truth: the adaptive search run on disjoint\n"
      "blocks of seeds of a dense probability sweep of one cell, its intervals against the\n"
      "dense grid's values (seconds)");
  c->add_option("DB", o.dbs, "Dense probability sweeps, e.g. results/groundtruth-2d-b12h6.sqlite")
      ->required()
      ->check(CLI::ExistingFile);
  c->add_option("--block", o.block, "Seeds per block (default 8)")->check(CLI::PositiveNumber);
  c->add_option("--out", o.out, "Folder for groundtruth.md");
  c->callback([&action] { action = [] { return bench_groundtruth(o); }; });
}

void add_bench_fcrit_command(CLI::App& bench, Action& action) {
  static FcritBenchOptions o;
  CLI::App* c = bench.add_subcommand(
      "fcrit",
      "The statistical method on synthetic cells of six generators with a known P(total | f):\n"
      "coverage of the intervals of P0, P_max, f_on and f_crit, and their bias");
  c->add_option("--cells", o.cells, "Synthetic cells per generator (default 500)")
      ->check(CLI::Range(10, 100000));
  c->add_option("--threads", o.threads,
                "Generators studied in parallel (default 1; the same numbers at any count)")
      ->check(CLI::Range(1, 64));
  c->add_option("--out", o.out, "Folder for fcrit.md");
  c->callback([&action] { action = [] { return bench_fcrit(o); }; });
}

}  // namespace hopperflow::cli
