// hopperflow bench profile: where a step of the paper's 2D and 3D scenes spends its time, by
// phase (System's phase clock, engine/dem/phase_times.hpp), during the discharge phase after the
// gate opens: the same window tools/bench times against LAMMPS.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <sstream>
#include <vector>

#include "common/format.hpp"
#include "dem/hopper.hpp"
#include "dem/pair_lanes.hpp"
#include "lab/shared.hpp"

namespace hopperflow::bench {
namespace {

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

// One timed window's numbers, per particle-step.
struct Window {
  std::vector<double> phase_ns;
  double other_ns = 0.0, total_ns = 0.0, pairs_per_particle = 0.0, steps_per_rebuild = 0.0;
  double particles = 0.0;
  double within_per_particle = 0.0, touching_per_particle = 0.0;  // at the window's end
  long steps = 0;
};

template <int Dim>
Window time_window(const dem::HopperRun<Dim>& filled, double until, int threads) {
  dem::HopperRun<Dim> run = filled;
  run.set_threads(threads);
  run.set_profiling(true);
  const auto start = dem::PhaseClock::Clock::now();
  run.advance_to(until);
  const double wall = std::chrono::duration<double>(dem::PhaseClock::Clock::now() - start).count();
  const dem::PhaseTimes& t = run.system().phase_times();
  const double per = 1e9 / t.particle_steps;
  Window w;
  for (const Phase& phase : kPhases) w.phase_ns.push_back(t.*phase.seconds * per);
  w.other_ns = (wall - t.total()) * per;
  w.total_ns = wall * per;
  w.pairs_per_particle = t.pair_entries / t.particle_steps;
  w.steps_per_rebuild = t.rebuilds ? static_cast<double>(t.steps) / static_cast<double>(t.rebuilds)
                                   : std::numeric_limits<double>::infinity();
  w.particles = t.particle_steps / static_cast<double>(t.steps);
  w.steps = t.steps;
  const auto counts = run.system().pair_counts();
  const double n = std::max<double>(1.0, static_cast<double>(run.system().particles().size()));
  w.within_per_particle = static_cast<double>(counts.within) / n;
  w.touching_per_particle = static_cast<double>(counts.touching) / n;
  return w;
}

// How far apart in the particle arrays the two particles of a pair-list entry are: the
// median and the 99th percentile of |j - i| (0 for an empty list).
struct IndexDistance {
  long median = 0, p99 = 0;
};
template <int Dim>
IndexDistance index_distance(const std::vector<dem::Pair<Dim>>& pairs) {
  if (pairs.empty()) return {};
  std::vector<long> d;
  d.reserve(pairs.size());
  for (const dem::Pair<Dim>& pr : pairs) d.push_back(std::labs(static_cast<long>(pr.j) - pr.i));
  auto at = [&](double q) {
    const auto k = static_cast<std::ptrdiff_t>(q * static_cast<double>(d.size() - 1));
    std::nth_element(d.begin(), d.begin() + k, d.end());
    return d[static_cast<std::size_t>(k)];
  };
  return {at(0.5), at(0.99)};  // a braced list runs left to right
}

// The phases of `repeat` timed windows of `steps` steps from t_open on each thread count, all
// from the same filled state, the thread counts taking turns: medians, ns per particle-step.
template <int Dim>
void profile_scene(const std::string& name, const BenchOptions& o, std::ostringstream& md) {
  const dem::Scene scene = load(o, name, o.sets);
  // Filled on the most threads asked for where they pay: the state is the same at any count.
  dem::HopperRun<Dim> filled(scene);
  if (scene.N >= kThreadsPayFrom)
    filled.set_threads(*std::max_element(o.threads.begin(), o.threads.end()));
  std::fprintf(stderr, "bench profile: %s, filling to t_open = %g s\n", name.c_str(), scene.t_open);
  filled.advance_to(scene.t_open);
  const IndexDistance apart = index_distance(filled.system().pairs());
  const double until = scene.t_open + static_cast<double>(o.steps) * scene.dt;
  std::vector<std::vector<Window>> runs(o.threads.size());
  for (int r = 0; r < o.repeat; ++r)
    for (std::size_t c = 0; c < o.threads.size(); ++c)
      runs[c].push_back(time_window(filled, until, o.threads[c]));
  auto med = [&](std::size_t c, auto get) {
    std::vector<double> v;
    for (const Window& w : runs[c]) v.push_back(get(w));
    return median(v);
  };
  const Window& first = runs[0][0];
  md << "### " << name << " (" << Dim << "D, " << fixed(first.particles, 0) << " particles, "
     << first.steps << " steps from t_open, skin " << fixed(scene.neighbour_skin() / scene.d_max, 2)
     << " D, median of " << o.repeat << ", pair kernel "
     << dem::pair_kernel_name(dem::pair_kernel()) << ")\n\n| phase |";
  for (int t : o.threads)
    md << " ns / particle-step, " << t << (t == 1 ? " thread" : " threads") << " | share |";
  md << "\n|---|";
  for (std::size_t c = 0; c < o.threads.size(); ++c) md << "---|---|";
  md << "\n";
  auto row = [&](const std::string& label, auto get) {
    md << "| " << label << " |";
    for (std::size_t c = 0; c < o.threads.size(); ++c) {
      const double v = med(c, get), all = med(c, [](const Window&w) { return w.total_ns; });
      md << " " << fixed(v, 1) << " | " << fixed(100.0 * v / all, 0) << " % |";
    }
    md << "\n";
  };
  for (std::size_t k = 0; k < std::size(kPhases); ++k)
    row(kPhases[k].name, [k](const Window& w) { return w.phase_ns[k]; });
  row("protocol (counting, curve, fill checks)", [](const Window& w) { return w.other_ns; });
  row("**whole step**", [](const Window& w) { return w.total_ns; });
  md << "\nPair-list entries per particle: "
     << fixed(med(0, [](const Window& w) { return w.pairs_per_particle; }), 2) << ", of which "
     << fixed(med(0, [](const Window& w) { return w.within_per_particle; }), 2)
     << " within reach and "
     << fixed(med(0, [](const Window& w) { return w.touching_per_particle; }), 2)
     << " touching at the window's end; steps per rebuild: "
     << fixed(med(0, [](const Window& w) { return w.steps_per_rebuild; }), 0)
     << "; the pairs' index distance |j - i| at t_open (the particles' order in memory): median "
     << apart.median << ", 99th percentile " << apart.p99 << ".";
  for (std::size_t c = 1; c < o.threads.size(); ++c)
    md << " " << o.threads[c] << " threads against " << o.threads[0] << ": "
       << fixed(med(0, [](const Window& w) { return w.total_ns; }) /
                    med(c, [](const Window& w) { return w.total_ns; }),
                2)
       << "x faster.";
  md << "\n\n";
}

}  // namespace

int run_profile(const BenchOptions& o) {
  std::ostringstream md;
  md << "## Where a step spends its time (`hopperflow bench profile`)\n\n";
  for (int dim : o.dims)
    if (dim == 2)
      profile_scene<2>("paper-2d", o, md);
    else
      profile_scene<3>("paper-3d", o, md);
  prepare_out(o);
  publish(o, "profile.md", md.str());
  return 0;
}

}  // namespace hopperflow::bench
