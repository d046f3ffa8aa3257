#include "dem/hopper.hpp"

#include <chrono>
#include <cmath>
#include <sstream>

#include "common/input_error.hpp"
#include "dem/random.hpp"

namespace hopperflow::dem {

const char* to_string(RunStatus status) {
  switch (status) {
    case RunStatus::ok:
      return "ok";
    case RunStatus::unstable:
      return "unstable";
    case RunStatus::escaped:
      return "escaped";
  }
  return "?";
}

RunStatus run_status_from(const std::string& text) {
  for (const RunStatus s : {RunStatus::ok, RunStatus::unstable, RunStatus::escaped})
    if (text == to_string(s)) return s;
  throw std::invalid_argument("unknown run status '" + text + "'");
}

double HopperGeometry::half_width(double z, double B, double alpha) const {
  return 0.5 * B + z * std::tan(alpha);
}

bool escaped_hopper(const Scene& s, double wall_height, double x, double y, double z) {
  if (s.dim == 3 && (y < 0.0 || y > s.W)) return true;
  return z >= 0.0 && z <= wall_height && std::abs(x) > 0.5 * s.B + z * std::tan(s.alpha);
}

std::vector<Vibrator> vibrators_of(const Scene& s) {
  std::vector<Vibrator> out;
  if (!s.vibrators) return out;
  const double ca = std::cos(s.alpha), sa = std::sin(s.alpha);
  for (double side : {-1.0, 1.0}) {
    Vibrator v;
    v.wall_point = Vec2(side * (0.5 * s.B + s.h * std::tan(s.alpha)), s.h);
    v.inward = Vec2(-side * ca, sa);  // the wall's normal pointing into the hopper
    v.centre = v.wall_point - (s.R_vib - s.A) * v.inward;
    v.R = s.R_vib;
    v.A = s.A;
    v.f = s.f;
    v.t_start = s.t_vib;
    v.flush_at_rest = s.vibrator_rest == VibratorRest::flush;
    out.push_back(v);
  }
  return out;
}

HopperGeometry hopper_geometry(const Scene& s, double wall_height) {
  HopperGeometry g;
  g.wall_height = wall_height;
  const double top = g.half_width(wall_height, s.B, s.alpha);
  g.left = {Vec2(-0.5 * s.B, 0.0), Vec2(-top, wall_height)};
  g.right = {Vec2(0.5 * s.B, 0.0), Vec2(top, wall_height)};
  g.gate = {Vec2(-0.5 * s.B, 0.0), Vec2(0.5 * s.B, 0.0)};
  g.vibrators = vibrators_of(s);
  return g;
}

namespace {

// Geometry of the fill's rows: centre spacing within a row and between rows, the jitter of a
// site, and the least distance of a centre from a wall.
struct RowGeometry {
  double spacing, jitter, clearance;
  explicit RowGeometry(double D)
      : spacing(1.1 * D), jitter(0.04 * D), clearance(0.5 * D + 0.02 * D + 0.04 * D) {}
};

// Half the span of the row centres at height z: the wedge's half width less the clearance.
double row_half_span(const Scene& s, const RowGeometry& g, double z) {
  return 0.5 * s.B + z * std::tan(s.alpha) - g.clearance / std::cos(s.alpha);
}

// Sites across the depth: y = 0 in 2D, evenly spaced in the slab in 3D.
std::vector<double> row_depth_sites(const Scene& s, const RowGeometry& g) {
  if (s.dim != 3) return {0.0};
  const double usable = s.W - 2.0 * g.clearance;
  if (usable < 0.0) throw InputError("W", "the slab must be deeper than one particle");
  const int ny = static_cast<int>(usable / g.spacing) + 1;
  const double y0 = g.clearance + 0.5 * (usable - (ny - 1) * g.spacing);
  std::vector<double> ys;
  ys.reserve(static_cast<std::size_t>(ny));
  for (int k = 0; k < ny; ++k) ys.push_back(y0 + k * g.spacing);
  return ys;
}

bool blocked_by_vibrator(const std::vector<Vibrator>& vibs, const RowGeometry& g, double x,
                         double z) {
  for (const Vibrator& v : vibs) {
    const double reach = max_radius(v) + g.clearance;
    if ((Vec2(x, z) - v.centre).squaredNorm() < reach * reach) return true;
  }
  return false;
}

}  // namespace

Fill plan_fill(const Scene& s) {
  Random rng(s.seed);
  const double D = s.d_max;
  const RowGeometry rg(D);
  Fill fill;
  fill.row_spacing = rg.spacing;
  fill.insert_speed = s.fill_speed;
  const double spacing = rg.spacing;  // centre spacing within a row
  const double jitter = rg.jitter;
  const double clearance = rg.clearance;  // centre to wall
  if (s.wall_height > 0.0) {
    fill.wall_height = s.wall_height;
  } else {
    fill.wall_height = auto_wall_height(s);
  }
  fill.insert_z = fill.wall_height - clearance;
  const std::vector<Vibrator> vibs = vibrators_of(s);
  // Sites of a row: across the width at the insertion height, and across the depth in 3D.
  const std::vector<double> ys = row_depth_sites(s, rg);
  const double usable = row_half_span(s, rg, fill.insert_z);
  const int nx = static_cast<int>(2.0 * usable / spacing) + 1;
  const double leftover = 2.0 * usable - (nx - 1) * spacing;
  std::size_t placed = 0;
  const std::size_t n = static_cast<std::size_t>(s.N);
  while (placed < n) {
    FillRow row;
    const double x0 = -usable + rng.uniform(0.0, leftover);
    for (int k = 0; k < nx && placed < n; ++k)
      for (double y0 : ys) {
        if (placed >= n) break;
        const double x = x0 + k * spacing + rng.uniform(-jitter, jitter);
        const double y = s.dim == 3 ? y0 + rng.uniform(-jitter, jitter) : 0.0;
        const double d = rng.truncated_normal(s.d_mean, s.d_sigma, s.d_min, s.d_max);
        const std::uint8_t colour = rng.uniform() < 0.5 ? 0 : 1;
        if (blocked_by_vibrator(vibs, rg, x, fill.insert_z)) continue;
        row.x.push_back(x);
        row.y.push_back(y);
        row.radius.push_back(0.5 * d);
        row.colour.push_back(colour);
        ++placed;
      }
    if (row.x.empty()) throw InputError("wall_height", "no room for a row of particles at the top");
    fill.rows.push_back(std::move(row));
  }
  return fill;
}

SystemSettings system_settings(const Scene& s, const Economies& economies) {
  SystemSettings set;
  set.particle_law = {s.k_n, s.k_na, s.c_n, s.tangential_stiffness(), s.mu};
  set.wall_law = {s.k_n, 0.0, s.c_n, s.tangential_stiffness(), s.wall_friction()};
  set.cohesion_range = s.cohesion_range;
  set.skin = s.neighbour_skin();
  set.g = s.g;
  set.overlap_limit = s.overlap_limit;
  set.economies = economies;
  return set;
}

template <int Dim>
System<Dim> build_system(const Scene& s, HopperGeometry& geometry, const Economies& economies) {
  System<Dim> sys(system_settings(s, economies));
  geometry = hopper_geometry(s, plan_fill(s).wall_height);
  sys.add_segment(geometry.left);
  sys.add_segment(geometry.right);
  sys.add_segment(geometry.gate, s.t_open);
  for (const Vibrator& v : geometry.vibrators) sys.add_vibrator(v);
  if constexpr (Dim == 3) {
    sys.add_plane({0.0, 1.0});
    sys.add_plane({s.W, -1.0});
  }
  return sys;
}

template <int Dim>
HopperRun<Dim>::HopperRun(const Scene& scene, const Economies& economies)
    : scene_((validate(scene), scene)),
      sys_(build_system<Dim>(scene_, geometry_, economies)),
      fill_(plan_fill(scene_)),
      heap_rng_(scene_.seed ^ 0x6a09e667f3bcc909ull) {
  if (scene_.dim != Dim) throw std::logic_error("HopperRun: scene dimension mismatch");
  total_steps_ = std::lround(scene_.t_end / scene_.dt);
  open_step_ = std::lround(scene_.t_open / scene_.dt);
  N_ = scene_.N;
  r_.dim = Dim;
  r_.N_requested = scene_.N;
  r_.wall_height = geometry_.wall_height;
}

template <int Dim>
void HopperRun<Dim>::set_frequency(double f) {
  if (sys_.time > scene_.t_vib + 0.5 * scene_.dt)
    throw std::logic_error("HopperRun::set_frequency after vibration started");
  scene_.f = f;
  sys_.set_vibrator_frequency(f);
  for (Vibrator& v : geometry_.vibrators) v.f = f;
}

// Adds the particles of the current row whose sites are clear: no particle centre within a row
// spacing of the site. A heap reaching the top (cohesive fills pile up at the walls) delays only
// the sites it covers.
template <int Dim>
void HopperRun<Dim>::insert_row() {
  if (scene_.fill_placement == FillPlacement::heap) {
    insert_heap_row();
    return;
  }
  const FillRow& row = fill_.rows[next_row_];
  if (placed_.empty()) placed_.assign(row.x.size(), false);
  const double clear_z = fill_.insert_z - fill_.row_spacing;
  std::vector<Vec<Dim>> high;
  for (const auto& x : sys_.particles().x)
    if (x[Space<Dim>::up] > clear_z) high.push_back(x);
  const double reach2 = fill_.row_spacing * fill_.row_spacing;
  bool all = true;
  for (std::size_t k = 0; k < row.x.size(); ++k) {
    if (placed_[k]) continue;
    const Vec<Dim> site = make_vec<Dim>(row.x[k], row.y[k], fill_.insert_z);
    bool free = true;
    for (const Vec<Dim>& x : high) free = free && (x - site).squaredNorm() >= reach2;
    if (!free) {
      all = false;
      continue;
    }
    sys_.add_particle(next_id_++, site, row.radius[k], scene_.rho, row.colour[k],
                      insert_velocity());
    placed_[k] = true;
  }
  if (all) {
    ++next_row_;
    placed_.clear();
  }
}

// Placement heap: the next row one row spacing above the highest particle (at most at the
// insertion height), its sites across the wedge's width at that height, 1.1 D apart, jittered and
// offset at random (a stream of its own), clear of the vibrators. The particles are the plan's,
// in its order. Rows stack as fast as the fill interval allows, so the fill is a loose lattice
// that collapses into the heap (largest speed about 0.11 m/s at B = 12 D, against 0.28 m/s for
// rows falling from the top); once the heap reaches the insertion height a row waits until the
// top is clear.
template <int Dim>
void HopperRun<Dim>::insert_heap_row() {
  const Scene& s = scene_;
  const Particles<Dim>& p = sys_.particles();
  const RowGeometry rg(s.d_max);
  double top = -std::numeric_limits<double>::infinity();
  for (const auto& x : p.x) top = std::max(top, x[Space<Dim>::up]);
  if (top > fill_.insert_z - fill_.row_spacing) return;  // the heap has reached the top
  const double z = std::min(fill_.insert_z, std::max(rg.clearance, top + fill_.row_spacing));
  const std::vector<double> ys = row_depth_sites(s, rg);
  const double usable = row_half_span(s, rg, z);
  const int nx = static_cast<int>(2.0 * usable / rg.spacing) + 1;
  const double leftover = 2.0 * usable - (nx - 1) * rg.spacing;
  const double x0 = -usable + heap_rng_.uniform(0.0, leftover);
  for (int k = 0; k < nx && next_row_ < fill_.rows.size(); ++k)
    for (double y0 : ys) {
      if (next_row_ >= fill_.rows.size()) break;
      const double x = x0 + k * rg.spacing + heap_rng_.uniform(-rg.jitter, rg.jitter);
      const double y = s.dim == 3 ? y0 + heap_rng_.uniform(-rg.jitter, rg.jitter) : 0.0;
      if (blocked_by_vibrator(geometry_.vibrators, rg, x, z)) continue;
      const FillRow& row = fill_.rows[next_row_];
      sys_.add_particle(next_id_++, make_vec<Dim>(x, y, z), row.radius[heap_k_], s.rho,
                        row.colour[heap_k_], insert_velocity());
      if (++heap_k_ == row.radius.size()) {
        heap_k_ = 0;
        ++next_row_;
      }
    }
}

// Escapes are counted at every count interval, from the fill on; discharge (removal below the
// orifice, t10, t50, t90 and the stop) once the gate is open.
template <int Dim>
void HopperRun<Dim>::count(bool gate_open) {
  const Scene& s = scene_;
  const Particles<Dim>& p = sys_.particles();
  const double floor_z = -s.remove_below;
  auto below = [&](std::size_t i) { return p.x[i][Space<Dim>::up] < floor_z; };
  auto out = [&](std::size_t i) {
    return escaped_hopper(s, geometry_.wall_height, p.x[i][0], Dim == 3 ? p.x[i][1] : 0.0,
                          p.x[i][Space<Dim>::up]);
  };
  if (sys_.settings()
          .economies.drop_discharged_particles) {  // escaped particles leave too, counted apart
    r_.escaped += sys_.remove_if(out);
    if (gate_open) r_.discharged += sys_.remove_if(below);
  } else {  // kept, falling freely below the hopper: counted where they are
    escaped_ids_.resize(static_cast<std::size_t>(next_id_), false);
    int n = 0;
    for (std::size_t i = 0; i < p.size(); ++i) {
      const std::size_t id = static_cast<std::size_t>(p.id[i]);
      if (!escaped_ids_[id] && out(i)) escaped_ids_[id] = true, ++r_.escaped;
      n += below(i) && !escaped_ids_[id] ? 1 : 0;
    }
    if (gate_open) r_.discharged = n;
  }
  if (r_.escaped > 0 && first_escape_ < 0.0) first_escape_ = sys_.time;
  if (!gate_open) return;
  std::optional<double>* marks[3] = {&r_.t10, &r_.t50, &r_.t90};
  const double levels[3] = {0.1, 0.5, 0.9};
  for (int k = 0; k < 3; ++k)
    if (!*marks[k] && r_.discharged >= levels[k] * N_ - 1e-9) *marks[k] = sys_.time;
  // The hopper is empty, or the class can no longer change.
  if (r_.discharged >= s.stop_fraction * N_ - 1e-9) finished_ = true;
  if (!finished_ && early_stop_ &&
      class_decided(*early_stop_, r_.discharged / N_, sys_.time, s.t_end))
    finished_ = r_.stopped_early = true;
}

template <int Dim>
void HopperRun<Dim>::advance_to(double t, const RunHooks<Dim>& hooks) {
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  const long target = std::min(total_steps_, std::lround(t / scene_.dt));
  const Scene& s = scene_;
  auto snapshots_due = [&] {
    while (hooks.on_snapshot && next_snapshot_ < hooks.snapshot_times.size() &&
           hooks.snapshot_times[next_snapshot_] <= sys_.time + 0.5 * s.dt) {
      hooks.on_snapshot(sys_, geometry_);
      ++next_snapshot_;
    }
  };
  snapshots_due();
  // Interval k is due once the clock reaches k * interval (to half a step); then the next is the
  // first one after the clock.
  auto due = [&](long k, double interval) { return sys_.time >= k * interval - 0.5 * s.dt; };
  auto following = [&](double interval) {
    return std::lround(std::floor((sys_.time + 0.5 * s.dt) / interval)) + 1;
  };
  double discharge_seconds = 0.0;
  auto discharge_start = start;
  while (!finished_ && step_ < target) {
    // Every protocol interval is a time: dt changes nothing but the integration.
    if (due(next_fill_, s.fill_interval)) {
      if (step_ < open_step_ && next_row_ < fill_.rows.size()) insert_row();
      next_fill_ = following(s.fill_interval);
    }
    if (step_ == open_step_) {
      r_.fill_complete = next_row_ == fill_.rows.size();
      r_.N = static_cast<int>(sys_.particles().size());
      N_ = std::max(1, r_.N);
      r_.fill_max_speed = sys_.max_speed();
      r_.fill_kinetic_energy = sys_.kinetic_energy();
      r_.fill_settled = r_.fill_complete && r_.fill_max_speed < kSettledSpeed;
      discharge_start = Clock::now();
    }
    if (sys_.time >= next_curve_ - 0.5 * s.dt) {
      r_.curve.push_back({sys_.time, r_.discharged / N_, sys_.kinetic_energy()});
      next_curve_ += s.curve_interval;
    }
    const double n_now = static_cast<double>(sys_.particles().size());
    sys_.step(s.dt);
    r_.particle_steps += n_now;
    if (step_ >= open_step_) discharge_particle_steps_ += n_now;
    ++step_;
    const bool count_due = due(next_count_, s.count_interval);
    if (count_due) next_count_ = following(s.count_interval);
    if (!sys_.instability().found && (count_due || step_ == total_steps_))
      count(step_ > open_step_);
    if (step_ > open_step_ && sys_.particles().size() == 0) finished_ = true;
    snapshots_due();
    if (hooks.on_progress && step_ % 16384 == 0) hooks.on_progress(sys_.time, r_.discharged / N_);
    if (sys_.instability().found) {
      const Instability& bad = sys_.instability();
      std::ostringstream d;
      d << bad.what << " at t = " << bad.time << " s, particle " << bad.particle << ", value "
        << bad.value;
      r_.status = RunStatus::unstable;
      r_.diagnostic = d.str();
      finished_ = true;
    }
  }
  if (step_ >= total_steps_) finished_ = true;
  // A run that ended early (everything discharged, or unstable) still delivers the snapshots it
  // was asked for: they show its final state.
  while (finished_ && hooks.on_snapshot && next_snapshot_ < hooks.snapshot_times.size()) {
    hooks.on_snapshot(sys_, geometry_);
    ++next_snapshot_;
  }
  const auto end = Clock::now();
  wall_seconds_ += std::chrono::duration<double>(end - start).count();
  if (step_ > open_step_) {
    discharge_seconds = std::chrono::duration<double>(end - discharge_start).count();
    discharge_seconds_ += discharge_seconds;
  }
}

template <int Dim>
RunResult HopperRun<Dim>::result() const {
  RunResult r = r_;
  r.curve.push_back({sys_.time, r.discharged / N_, sys_.kinetic_energy()});
  r.steps = step_;
  r.t_stop = sys_.time;
  const VibrationMeasures vibration = vibration_measures(scene_, sys_.time);
  r.gamma = vibration.gamma;
  r.peak_speed = vibration.peak_speed;
  r.cycles = vibration.cycles;
  r.discharged_fraction = r.discharged / N_;
  r.max_overlap_ratio = sys_.max_overlap_ratio();
  r.kinetic_energy = sys_.kinetic_energy();
  r.rebuilds = sys_.rebuilds();
  if (r.escaped > 0 && r.status == RunStatus::ok) {
    std::ostringstream d;
    d << r.escaped
      << " particle(s) left the hopper other than through the orifice, the first by t = "
      << first_escape_ << " s";
    r.status = RunStatus::escaped;
    r.diagnostic = d.str();
  }
  r.wall_seconds = wall_seconds_;
  r.ns_per_particle_step = r.particle_steps > 0 ? wall_seconds_ * 1e9 / r.particle_steps : 0.0;
  r.discharge_ns_per_particle_step =
      discharge_particle_steps_ > 0 ? discharge_seconds_ * 1e9 / discharge_particle_steps_ : 0.0;
  if (step_ <= open_step_) {  // stopped before the gate opened
    r.N = static_cast<int>(sys_.particles().size());
    r.fill_complete = false;
    r.fill_max_speed = sys_.max_speed();
    r.fill_settled = false;
  }
  return r;
}

template <int Dim>
RunResult run_hopper(const Scene& s, const RunHooks<Dim>& hooks, const Economies& economies) {
  HopperRun<Dim> run(s, economies);
  run.advance_to(s.t_end, hooks);
  return run.result();
}

RunResult run_scene(const Scene& s, const Economies& economies) {
  if (s.dim == 3) return run_hopper<3>(s, {}, economies);
  if (s.dim == 2) return run_hopper<2>(s, {}, economies);
  validate(s);
  throw InputError("dim", "must be 2 or 3");
}

template System<2> build_system<2>(const Scene&, HopperGeometry&, const Economies&);
template System<3> build_system<3>(const Scene&, HopperGeometry&, const Economies&);
template class HopperRun<2>;
template class HopperRun<3>;
template RunResult run_hopper<2>(const Scene&, const RunHooks<2>&, const Economies&);
template RunResult run_hopper<3>(const Scene&, const RunHooks<3>&, const Economies&);

}  // namespace hopperflow::dem
