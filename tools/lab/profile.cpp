// hopperflow bench profile: where a step of the paper's 2D and 3D scenes spends its time, by
// phase (System's phase clock, engine/dem/phase_times.hpp), during the discharge phase after the
// gate opens: the same window tools/bench times against LAMMPS.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <limits>
#include <sstream>
#include <vector>

#include "common/files.hpp"
#include "common/format.hpp"
#include "common/input_error.hpp"
#include "dem/hopper.hpp"
#include "io/scene_json.hpp"
#include "io/schemas.hpp"
#include "lab/lab.hpp"

namespace hopperflow::bench {
namespace {

double median_of(std::vector<double> v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

dem::Scene scene_named(const BenchOptions& o, const std::string& name) {
  const std::string path = (std::filesystem::path(o.scenes) / (name + ".json")).string();
  if (!std::filesystem::exists(path))
    throw InputError("--scenes",
                     "no '" + path + "' (run from the repository root, or give the folder)");
  return io::scene_from_json(io::read_json_file(path, "--scenes"), path + ":");
}

struct Phase {
  const char* name;
  double dem::PhaseTimes::*seconds;
};
constexpr Phase kPhases[] = {{"neighbour and wall lists (rebuild)", &dem::PhaseTimes::rebuild},
                             {"velocity predictor, forces cleared", &dem::PhaseTimes::predict},
                             {"particle pairs", &dem::PhaseTimes::pairs},
                             {"wedge walls and gate", &dem::PhaseTimes::segments},
                             {"vibrators", &dem::PhaseTimes::vibrators},
                             {"front and back planes", &dem::PhaseTimes::planes},
                             {"integration", &dem::PhaseTimes::integrate}};

// The phases of `repeat` timed windows of `steps` steps from t_open, each from the same filled
// state: medians, in ns per particle-step.
template <int Dim>
void profile_scene(const std::string& name, const BenchOptions& o, std::ostringstream& md) {
  const dem::Scene scene = scene_named(o, name);
  dem::HopperRun<Dim> filled(scene);
  std::fprintf(stderr, "bench profile: %s, filling to t_open = %g s\n", name.c_str(), scene.t_open);
  filled.advance_to(scene.t_open);
  const double until = scene.t_open + static_cast<double>(o.steps) * scene.dt;
  std::vector<std::vector<double>> ns(std::size(kPhases));
  std::vector<double> other, total, pairs_per_particle, steps_per_rebuild;
  for (int r = 0; r < o.repeat; ++r) {
    dem::HopperRun<Dim> run = filled;
    run.set_profiling(true);
    const auto start = dem::PhaseClock::Clock::now();
    run.advance_to(until);
    const double wall =
        std::chrono::duration<double>(dem::PhaseClock::Clock::now() - start).count();
    const dem::PhaseTimes& t = run.system().phase_times();
    const double per = 1e9 / t.particle_steps;
    for (std::size_t k = 0; k < std::size(kPhases); ++k)
      ns[k].push_back(t.*kPhases[k].seconds * per);
    other.push_back((wall - t.total()) * per);
    total.push_back(wall * per);
    pairs_per_particle.push_back(t.pair_entries / t.particle_steps);
    steps_per_rebuild.push_back(t.rebuilds ? static_cast<double>(t.steps) / t.rebuilds
                                           : std::numeric_limits<double>::infinity());
    if (r == 0)
      md << "### " << name << " (" << Dim << "D, "
         << fixed(t.particle_steps / static_cast<double>(t.steps), 0) << " particles, " << t.steps
         << " steps from t_open, median of " << o.repeat << ")\n\n";
  }
  const double all = median_of(total);
  md << "| phase | ns / particle-step | share |\n|---|---|---|\n";
  auto row = [&](const char* name, double v) {
    md << "| " << name << " | " << fixed(v, 1) << " | " << fixed(100.0 * v / all, 0) << " % |\n";
  };
  for (std::size_t k = 0; k < std::size(kPhases); ++k) row(kPhases[k].name, median_of(ns[k]));
  row("protocol (counting, curve, fill checks)", median_of(other));
  md << "| **whole step** | **" << fixed(all, 1) << "** | 100 % |\n\n"
     << "Pair-list entries per particle: " << fixed(median_of(pairs_per_particle), 2)
     << "; steps per rebuild: " << fixed(median_of(steps_per_rebuild), 0) << ".\n\n";
}

}  // namespace

int run_profile(const BenchOptions& o) {
  std::ostringstream md;
  md << "## Where a step spends its time (`hopperflow bench profile`, single thread)\n\n";
  for (int dim : o.dims)
    if (dim == 2)
      profile_scene<2>("paper-2d", o, md);
    else
      profile_scene<3>("paper-3d", o, md);
  std::cout << md.str() << std::flush;
  if (!o.out.empty()) make_out_dir(o.out);
  if (!o.out.empty()) write_file((std::filesystem::path(o.out) / "profile.md").string(), md.str());
  return 0;
}

}  // namespace hopperflow::bench
