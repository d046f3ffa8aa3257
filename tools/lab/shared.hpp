// What the experiments of tools/lab share (internal to the lab library; the public API is
// lab.hpp): scenes loaded with overrides, small statistics, table numbers, a run with its
// economies, what a run's curve says, and where the tables and files go.
#pragma once

#include <chrono>
#include <string>
#include <vector>

#include "dem/hopper.hpp"
#include "dem/pair_lanes.hpp"
#include "lab/lab.hpp"

namespace hopperflow::bench {

using Clock = std::chrono::steady_clock;

// Particles from which a step on two threads is faster than on one (`bench scaling`,
// docs/performance.md): the benches fill smaller scenes on one thread (the same state).
inline constexpr int kThreadsPayFrom = 5000;

// The scene NAME.json of --scenes with `sets` (key=value) applied.
dem::Scene load(const BenchOptions& o, const std::string& name,
                const std::vector<std::string>& sets);

double median(std::vector<double> v);       // NaN if empty
double mean(const std::vector<double>& v);  // NaN if empty

// fixed() for tables, with a dash for what was not measured (NaN).
std::string num(double v, int digits = 3);

// The pair kernels of --kernels, in the order given; without any, the one runs use.
std::vector<dem::PairKernel> kernels_asked(const BenchOptions& o);

// A scene and the economies it runs with (default: every skip that changes nothing); implicit,
// so that a scene alone is a Setup.
struct Setup {
  Setup(const dem::Scene& s, dem::Economies e = {}) : scene(s), economies(e) {}
  dem::Scene scene;
  dem::Economies economies;
};

dem::RunResult run(const Setup& s);

// The economies with the pair law in single precision or not (the experiment of accuracy).
dem::Economies single_precision(bool on);

// Discharged fraction at time t from a run's curve (1 ms samples; the last value holds after
// the run stopped).
double fraction_at(const dem::RunResult& r, double t);

// The run's flow class (sweeps::classify with the default thresholds).
std::string flow_class(const dem::RunResult& r);

// Bitwise the same run: the same curve (fraction and kinetic energy), count and t50.
bool same_curve(const dem::RunResult& a, const dem::RunResult& b);

// Writes `text` to DIR/name (if --out) and to stdout.
void publish(const BenchOptions& o, const std::string& name, const std::string& text);

// Makes the --out folder, if one was given.
void prepare_out(const BenchOptions& o);

// DIR/name for --out DIR.
std::string out_path(const BenchOptions& o, const std::string& name);

}  // namespace hopperflow::bench
