// The benchmark experiments of `hopperflow bench` (docs/performance.md), as a library: each writes
// its table to stdout and, with `out`, the table, PNG plots and raw numbers (JSON) into that
// folder; each returns the exit status (stress: 1 if a case ended without a clear status).
#pragma once

#include <string>
#include <vector>

namespace hopperflow::bench {

struct BenchOptions {
  std::string scenes = "sweeps/scenes";  // folder with paper-2d.json and paper-3d.json
  std::string out;                       // folder for tables, plots and raw numbers
  int seeds = 6;
  int repeat = 3;
  std::vector<int> sizes{1000, 2500, 5000, 10000};
  long steps = 5000;
  std::vector<int> dims{2, 3};       // profile: the paper's 2D and 3D scenes
  std::vector<int> threads{1};       // profile, scaling: threads inside a step, side by side
  std::vector<std::string> sets;     // profile, scaling: scene overrides, NAME=VALUE
  std::vector<std::string> kernels;  // scaling, footprint: 3D pair kernels side by side; empty:
                                     // the default
  std::vector<int> copies{1, 2, 3, 4, 5};  // footprint: copies of the bed side by side
  int evict_mb = 0;  // footprint: a buffer swept before every step, MB (0: none)
  bool quick = false;
};

int run_accuracy(const BenchOptions& o);     // time step and skin against a fine reference
int run_float_check(const BenchOptions& o);  // what single-precision positions would lose
int run_savings(const BenchOptions& o);      // each shortcut off and on
int run_scaling(const BenchOptions& o);      // 3D cost per particle-step against N
int run_stress(const BenchOptions& o);       // hard scenes must end ok or unstable, finite
int run_impact(const BenchOptions& o);       // one collision against the analytic spring-dashpot
int run_profile(const BenchOptions& o);      // a step's time by phase, 2D and 3D
int run_footprint(const BenchOptions& o);    // a pair's cost against the bed's footprint

}  // namespace hopperflow::bench
