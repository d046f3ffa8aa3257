#include "sweeps/arch_study.hpp"

#include <cmath>
#include <map>
#include <sstream>

#include "common/format.hpp"
#include "common/input_error.hpp"
#include "dem/hopper.hpp"
#include "sweeps/sweep_spec.hpp"

namespace hopperflow::sweeps {
namespace {

// A replicate's bed counts as blocked when less than this fraction has left by t_vib.
constexpr double kBlockedBelow = 0.05;

// A replicate's bed that discharged at least this fraction by t_end did not hold.
constexpr double kHeldBelow = 0.9;

// The phases of the last cycle at which a vibrated bed is read.
constexpr int kPhases = 8;

struct Outcome {
  dem::ArchState at_vib, at_end;
  double fraction_at_vib = 0.0, fraction_at_end = 0.0;
};

// To t_vib unvibrated (the state is the same at every f, and so are the contact forces, which
// would otherwise see the vibrators start to move), then on to t_end at f.
template <int Dim>
Outcome settle(dem::Scene scene, int strong, double f) {
  scene.f = 0.0;
  dem::HopperRun<Dim> run(scene);
  run.advance_to(scene.t_vib);
  Outcome o;
  o.at_vib = dem::measure_arch(run.system(), scene, strong);
  o.fraction_at_vib = run.result().discharged_fraction;
  if (f > 0.0) {
    scene.f = f;
    run.set_frequency(f);
    // The last cycle read at kPhases phases: the supports averaged over them, the gap at its
    // smallest (the vibrator at full stroke), the rest at t_end.
    const double start = std::max(scene.t_vib, scene.t_end - 1.0 / f);
    double vibrators = 0.0, walls = 0.0, gap = INFINITY;
    for (int k = 1; k <= kPhases; ++k) {
      run.advance_to(start + (scene.t_end - start) * k / kPhases);
      o.at_end = dem::measure_arch(run.system(), scene, strong);
      vibrators += o.at_end.vibrator_support / kPhases;
      walls += o.at_end.wall_support / kPhases;
      gap = std::min(gap, o.at_end.vibrator_gap);
    }
    o.at_end.vibrator_support = vibrators;
    o.at_end.wall_support = walls;
    o.at_end.vibrator_gap = gap;
    o.fraction_at_end = run.result().discharged_fraction;
  }
  return o;
}

struct Task {
  std::size_t cell = 0, replicate = 0;
  dem::Scene scene;
};

// Mean and standard error of the values.
std::string mean_se(const std::vector<double>& v, int digits) {
  if (v.empty()) return "–";
  double s = 0.0;
  for (double x : v) s += x;
  const double m = s / static_cast<double>(v.size());
  double ss = 0.0;
  for (double x : v) ss += (x - m) * (x - m);
  const double n = static_cast<double>(v.size());
  const double se = v.size() > 1 ? std::sqrt(ss / (n - 1.0) / n) : 0.0;
  return fixed(m, digits) + " ± " + fixed(se, digits);
}

}  // namespace

std::vector<ArchCell> run_arch_study(const std::vector<std::string>& sweep_files, int threads,
                                     int strong, double f) {
  std::vector<ArchCell> cells;
  std::vector<Task> tasks;
  for (const std::string& file : sweep_files) {
    const SweepSpec spec = load_sweep(file);
    if (spec.mode != Mode::probability)
      throw InputError(file, "is not a probability sweep: the study reads its replicates");
    std::map<std::string, bool> seen;
    for (const Cell& c : expand(spec)) {
      std::string label;
      for (const auto& [name, value] : c.params.items())
        if (name != "f") label += (label.empty() ? "" : " ") + name + "=" + value_key(value);
      if (seen[label]) continue;
      seen[label] = true;
      ArchCell cell;
      cell.sweep = spec.name;
      cell.label = label;
      cell.D = c.scene.d_max;
      for (int r = 0; r < spec.probability.replicates; ++r) {
        Task t{cells.size(), static_cast<std::size_t>(r), c.scene};
        t.scene.seed = c.scene.seed + static_cast<std::uint64_t>(r);  // as the sweep's replicate
        cell.seeds.push_back(t.scene.seed);
        tasks.push_back(t);
      }
      cell.states.resize(cell.seeds.size());
      cell.blocked.resize(cell.seeds.size());
      if (f > 0.0) {
        cell.after.resize(cell.seeds.size());
        cell.fraction.resize(cell.seeds.size());
      }
      cells.push_back(std::move(cell));
    }
  }
  const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(tasks.size());
  std::vector<Outcome> out(tasks.size());
#pragma omp parallel for num_threads(std::max(1, threads)) schedule(dynamic, 1)
  for (std::ptrdiff_t k = 0; k < n; ++k) {
    const dem::Scene& s = tasks[static_cast<std::size_t>(k)].scene;
    out[static_cast<std::size_t>(k)] =
        s.dim == 3 ? settle<3>(s, strong, f) : settle<2>(s, strong, f);
  }
  for (std::size_t k = 0; k < tasks.size(); ++k) {
    ArchCell& c = cells[tasks[k].cell];
    const std::size_t r = tasks[k].replicate;
    c.states[r] = out[k].at_vib;
    c.blocked[r] = out[k].fraction_at_vib < kBlockedBelow;
    if (f > 0.0) {
      c.after[r] = out[k].at_end;
      c.fraction[r] = out[k].fraction_at_end;
    }
  }
  return cells;
}

namespace {

// The columns of a row: means and standard errors over the replicates kept; the lower surface
// as the mean of each bin over the replicates with a particle above it.
std::string arch_row(const std::vector<const dem::ArchState*>& kept, double D) {
  std::vector<double> vib, wall, gap, height, on_vib;
  std::vector<std::vector<double>> bins;
  for (const dem::ArchState* a : kept) {
    vib.push_back(a->vibrator_support);
    wall.push_back(a->wall_support);
    gap.push_back(a->vibrator_gap / D);
    height.push_back(a->strong_median_height / D);
    on_vib.push_back(a->strong > 0 ? static_cast<double>(a->strong_on_vibrators) / a->strong : 0.0);
    bins.resize(std::max(bins.size(), a->profile.size()));
    for (std::size_t b = 0; b < a->profile.size(); ++b)
      if (!std::isnan(a->profile[b])) bins[b].push_back(a->profile[b] / D);
  }
  std::string profile;
  for (const std::vector<double>& b : bins) {
    double s = 0.0;
    for (double z : b) s += z;
    if (!profile.empty()) profile += ' ';
    profile += b.empty() ? std::string("–") : fixed(s / static_cast<double>(b.size()), 1);
  }
  return mean_se(vib, 3) + " | " + mean_se(wall, 3) + " | " + mean_se(gap, 2) + " | " +
         mean_se(height, 2) + " | " + mean_se(on_vib, 2) + " | " + profile;
}

std::string arch_header(const std::string& kept, int strong) {
  return "| sweep | cell | " + kept +
         " | vibrators carry | walls carry | gap to the vibrators (D) | strongest " +
         std::to_string(strong) +
         ": median height (D) | of them on a vibrator | lower surface, D above the orifice, "
         "bin by bin from the left |\n"
         "|---|---|---|---|---|---|---|---|---|\n";
}

}  // namespace

std::string arch_markdown(const std::vector<ArchCell>& cells, int strong, double f) {
  std::ostringstream o;
  o << "**At t_vib, before vibration (the replicates whose bed held)**\n\n";
  o << arch_header("blocked", strong);
  for (const ArchCell& c : cells) {
    std::vector<const dem::ArchState*> kept;
    for (std::size_t r = 0; r < c.states.size(); ++r)
      if (c.blocked[r]) kept.push_back(&c.states[r]);
    o << "| " << c.sweep << " | " << c.label << " | " << kept.size() << "/" << c.states.size()
      << " | " << arch_row(kept, c.D) << " |\n";
  }
  if (!(f > 0.0)) return o.str();
  o << "\n**At t_end, after vibration at " << format_number(f)
    << " Hz (the replicates blocked at t_vib that still held: discharged below "
    << format_number(kHeldBelow) << ")**\n\n";
  o << arch_header("held", strong);
  for (const ArchCell& c : cells) {
    std::vector<const dem::ArchState*> kept;
    int blocked = 0;
    for (std::size_t r = 0; r < c.after.size(); ++r) {
      if (!c.blocked[r]) continue;
      ++blocked;
      if (c.fraction[r] < kHeldBelow) kept.push_back(&c.after[r]);
    }
    o << "| " << c.sweep << " | " << c.label << " | " << kept.size() << "/" << blocked << " | "
      << arch_row(kept, c.D) << " |\n";
  }
  return o.str();
}

}  // namespace hopperflow::sweeps
