// The helpers every experiment of tools/lab uses (lab/shared.hpp).
#include "lab/shared.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <limits>
#include <numeric>

#include "common/files.hpp"
#include "common/format.hpp"
#include "common/input_error.hpp"
#include "io/scene_json.hpp"
#include "io/schemas.hpp"
#include "sweeps/bisection.hpp"

namespace hopperflow::bench {

dem::Scene load(const BenchOptions& o, const std::string& name,
                const std::vector<std::string>& sets) {
  const std::string path = (std::filesystem::path(o.scenes) / (name + ".json")).string();
  if (!std::filesystem::exists(path))
    throw InputError("--scenes",
                     "no '" + path + "' (run from the repository root, or give the folder)");
  return io::scene_from_json(io::apply_overrides(io::read_json_file(path, "--scenes"), sets),
                             path + ":");
}

std::vector<dem::PairKernel> kernels_asked(const BenchOptions& o) {
  std::vector<dem::PairKernel> kernels;
  for (const std::string& k : o.kernels)
    kernels.push_back(k == "scalar" ? dem::PairKernel::scalar : dem::PairKernel::lanes);
  if (kernels.empty()) kernels.push_back(dem::pair_kernel());
  return kernels;
}

double median(std::vector<double> v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double mean(const std::vector<double>& v) {
  return v.empty() ? std::numeric_limits<double>::quiet_NaN()
                   : std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
}

std::string num(double v, int digits) {
  return std::isfinite(v) ? fixed(v, digits) : "–";
}

dem::RunResult run(const Setup& s) {
  return dem::run_scene(s.scene, s.economies);
}

dem::Economies single_precision(bool on) {
  dem::Economies e;
  e.single_precision_contacts = on;
  return e;
}

double fraction_at(const dem::RunResult& r, double t) {
  const auto& c = r.curve;
  if (c.empty()) return 0.0;
  if (t >= c.back().t) return c.back().fraction;
  const auto it = std::upper_bound(c.begin(), c.end(), t,
                                   [](double x, const dem::CurvePoint& p) { return x < p.t; });
  if (it == c.begin()) return c.front().fraction;
  const auto& b = *it;
  const auto& a = *(it - 1);
  return a.fraction + (b.fraction - a.fraction) * (t - a.t) / (b.t - a.t);
}

std::string flow_class(const dem::RunResult& r) {
  return std::string(
      sweeps::to_string(sweeps::classify(r.discharged_fraction, sweeps::Thresholds{})));
}

bool same_curve(const dem::RunResult& a, const dem::RunResult& b) {
  if (a.curve.size() != b.curve.size() || a.discharged != b.discharged || a.t50 != b.t50)
    return false;
  for (std::size_t k = 0; k < a.curve.size(); ++k)
    if (a.curve[k].fraction != b.curve[k].fraction ||
        a.curve[k].kinetic_energy != b.curve[k].kinetic_energy)
      return false;
  return true;
}

void publish(const BenchOptions& o, const std::string& name, const std::string& text) {
  std::cout << text << std::flush;
  if (o.out.empty()) return;
  write_file((std::filesystem::path(o.out) / name).string(), text);
}

void prepare_out(const BenchOptions& o) {
  if (!o.out.empty()) make_out_dir(o.out);
}

std::string out_path(const BenchOptions& o, const std::string& name) {
  return (std::filesystem::path(o.out) / name).string();
}

}  // namespace hopperflow::bench
