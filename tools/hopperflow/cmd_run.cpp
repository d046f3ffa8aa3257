// hopperflow run: one DEM simulation of a scene.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "command.hpp"
#include "common/input_error.hpp"
#include "dem/hopper.hpp"
#include "dem/stress_state.hpp"
#include "io/result_json.hpp"
#include "io/scene_json.hpp"
#include "io/schemas.hpp"
#include "io/vtk.hpp"
#include "render/snapshot.hpp"

namespace hopperflow::cli {
namespace {

using nlohmann::json;

struct RunOptions {
  std::string scene;
  std::vector<std::string> sets;
  std::string out;
  std::vector<double> snapshots;
  bool quiet = false;
  int threads = 1;
};

template <int Dim>
render::SnapshotData snapshot_of(const dem::System<Dim>& sys, const dem::HopperGeometry& g,
                                 const dem::Scene& s) {
  render::SnapshotData d;
  const auto& p = sys.particles();
  std::vector<std::size_t> order(p.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  if constexpr (Dim == 3)  // back to front: larger y is further away
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t a, std::size_t b) { return p.x[a][1] > p.x[b][1]; });
  for (std::size_t i : order) {
    d.x.push_back(p.x[i][0]);
    d.z.push_back(p.x[i][dem::Space<Dim>::up]);
    d.radius.push_back(p.radius[i]);
    d.colour.push_back(p.colour[i]);
  }
  for (const dem::SegmentWall* w : {&g.left, &g.right})
    d.segments.push_back({w->a.x(), w->a.y(), w->b.x(), w->b.y()});
  if (sys.time < s.t_open) d.segments.push_back({g.gate.a.x(), 0.0, g.gate.b.x(), 0.0});
  for (const dem::Vibrator& v : g.vibrators)
    d.circles.push_back({v.centre.x(), v.centre.y(), dem::radius(v, sys.time)});
  for (const auto& c : sys.contact_records())
    d.forces.push_back(
        {c.point[0], c.point[dem::Space<Dim>::up], c.force[0], c.force[dem::Space<Dim>::up]});
  const double top = g.half_width(g.wall_height, s.B, s.alpha);
  d.view_x0 = -top - 2 * s.d_max;
  d.view_x1 = top + 2 * s.d_max;
  d.view_z0 = -s.remove_below;
  d.view_z1 = g.wall_height + s.d_max;
  char title[160];
  std::snprintf(title, sizeof title, "%dD  B = %.3g D  h = %.3g D  f = %.3g Hz  t = %.3f s", Dim,
                s.B / s.d_max, s.h / s.d_max, s.f, sys.time);
  d.title = title;
  return d;
}

template <int Dim>
io::VtkParticles vtk_of(const dem::System<Dim>& sys) {
  io::VtkParticles v;
  const auto& p = sys.particles();
  v.time = sys.time;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double y = Dim == 3 ? p.x[i][1] : 0.0, vy = Dim == 3 ? p.v[i][1] : 0.0;
    v.position.push_back({p.x[i][0], y, p.x[i][dem::Space<Dim>::up]});
    v.velocity.push_back({p.v[i][0], vy, p.v[i][dem::Space<Dim>::up]});
    v.radius.push_back(p.radius[i]);
    v.id.push_back(p.id[i]);
    v.colour.push_back(p.colour[i]);
  }
  return v;
}

template <int Dim>
dem::RunResult run_with_output(const dem::Scene& s, const RunOptions& o) {
  dem::RunHooks<Dim> hooks;
  const auto start = std::chrono::steady_clock::now();
  bool progress_shown = false;
  if (!o.quiet)
    hooks.on_progress = [&](double t, double fraction) {
      const double elapsed =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      if (elapsed < 3.0) return;
      std::fprintf(stderr,
                   "\rrun: t = %.4f / %.3f s, discharged %.3f, %.0f s elapsed, ETA %.0f s   ", t,
                   s.t_end, fraction, elapsed, elapsed * (s.t_end - t) / std::max(t, 1e-9));
      progress_shown = true;
    };
  if (!o.out.empty()) {
    hooks.snapshot_times = o.snapshots;
    if (hooks.snapshot_times.empty()) hooks.snapshot_times = {s.t_open, s.t_vib, s.t_end};
    std::sort(hooks.snapshot_times.begin(), hooks.snapshot_times.end());
    hooks.on_snapshot = [&](const dem::System<Dim>& sys, const dem::HopperGeometry& g) {
      char stem[64];
      std::snprintf(stem, sizeof stem, "/snapshot_t%.4f", sys.time);
      render::write_snapshot_png(snapshot_of(sys, g, s), o.out + stem + ".png");
      io::write_vtk(vtk_of(sys), o.out + stem + ".vtk");
      // The stress state in 2 D bands: orientation of the strongest quarter of contact forces.
      std::ostringstream bands;
      bands << "z_lo_D,z_hi_D,strong_contacts,major_direction_from_horizontal_deg,anisotropy\n";
      for (const dem::ForceBand& b :
           dem::force_orientation_bands(sys, 2.0 * s.d_max, g.wall_height))
        bands << b.z_lo / s.d_max << "," << b.z_hi / s.d_max << "," << b.contacts << ","
              << b.angle_deg << "," << b.anisotropy << "\n";
      write_file(o.out + stem + "_force_bands.csv", bands.str());
    };
  }
  dem::Economies economies;
  economies.threads = o.threads;
  dem::RunResult r = dem::run_hopper<Dim>(s, hooks, economies);
  if (progress_shown) std::fprintf(stderr, "\n");
  return r;
}

int run(const RunOptions& o) {
  json doc = io::read_json_file(o.scene, "SCENE");
  if (!doc.is_object()) throw InputError(o.scene, "a scene file holds a JSON object");
  doc = io::apply_overrides(doc, o.sets);
  const dem::Scene s = io::scene_from_json(doc, o.scene + ":");
  for (double t : o.snapshots)
    if (!(t >= 0.0 && t <= s.t_end))
      throw InputError("--snapshots",
                       "times must lie in [0, t_end = " + std::to_string(s.t_end) + "] s");
  if (!o.out.empty()) make_out_dir(o.out);
  const dem::RunResult r = s.dim == 3 ? run_with_output<3>(s, o) : run_with_output<2>(s, o);
  if (!r.fill_complete)
    std::fprintf(stderr, "run: warning: only %d of %d particles were filled by t_open\n", r.N,
                 r.N_requested);
  else if (!r.fill_settled)
    std::fprintf(stderr,
                 "run: warning: the fill had not settled when the gate opened (max speed %.3g m/s "
                 ">= %.3g m/s)\n",
                 r.fill_max_speed, dem::kSettledSpeed);
  if (r.status != dem::RunStatus::ok)
    std::fprintf(stderr, "run: %s: %s\n", dem::to_string(r.status), r.diagnostic.c_str());
  const json result = io::result_json(r);
  if (!o.out.empty()) {
    std::ostringstream curve;
    curve << "t_s,discharged_fraction,kinetic_energy_J\n";
    curve.precision(9);
    for (const dem::CurvePoint& c : r.curve)
      curve << c.t << "," << c.fraction << "," << c.kinetic_energy << "\n";
    write_file(o.out + "/discharge.csv", curve.str());
    write_file(o.out + "/result.json",
               json{{"scene", io::scene_to_json(s)}, {"result", result}}.dump(2) + "\n");
  }
  std::cout << result.dump() << "\n";
  return 0;
}

}  // namespace

void add_run_command(CLI::App& app, Action& action) {
  static RunOptions o;
  CLI::App* cmd = app.add_subcommand(
      "run",
      "Run one DEM scene and print its result as JSON: discharged_fraction, t10/t50/t90 (s),\n"
      "max_overlap_ratio, status (ok|unstable), steps, particle_steps, wall_seconds,\n"
      "ns_per_particle_step, ...");
  cmd->add_option("SCENE", o.scene,
                  "Scene file (schemas/scene.schema.json), e.g. sweeps/scenes/paper-2d.json")
      ->required();
  cmd->add_option(
      "--set", o.sets,
      "Override a scene field, NAME=VALUE (repeatable). Lengths B, h, A, R_vib, W in D;\n"
      "f in Hz; k_na, k_n, k_t in N/m; dt, t_open, t_vib, t_end in s; mu, mu_wall, N,\n"
      "seed, dim as numbers");
  cmd->add_option("--out", o.out,
                  "Folder for discharge.csv, result.json and, at each snapshot time, a picture\n"
                  "(PNG), a VTK file and the contact-force orientation in 2 D bands (CSV)");
  cmd->add_option("--snapshots", o.snapshots,
                  "Snapshot times in s, comma-separated (default t_open, t_vib, t_end)")
      ->delimiter(',');
  cmd->add_flag("--quiet", o.quiet, "No progress line on stderr");
  cmd->add_option("--threads", o.threads,
                  "Threads inside each step (default 1): the same result at any count; pays\n"
                  "from a few thousand particles on (docs/performance.md)")
      ->check(CLI::Range(1, 256));
  cmd->callback([&action] { action = [] { return run(o); }; });
}

}  // namespace hopperflow::cli
