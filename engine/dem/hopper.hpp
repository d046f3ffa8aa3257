// The vibrated wedge hopper of paper section 3.2 (Fig 5): geometry, fill, and the protocol
// fill -> settle -> open the gate -> vibrate -> end, with discharge counting.
#pragma once

#include <functional>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "dem/early_stop.hpp"
#include "dem/random.hpp"
#include "dem/run_result.hpp"
#include "dem/scene.hpp"
#include "dem/system.hpp"
#include "dem/walls.hpp"

namespace hopperflow::dem {

// The walls of the hopper in the x-z plane: the wedge walls meet the orifice [-B/2, B/2] at
// z = 0 and rise at alpha from the vertical to wall_height.
struct HopperGeometry {
  SegmentWall left, right;
  SegmentWall gate;                 // the orifice's lid until t_open
  std::vector<Vibrator> vibrators;  // left then right (empty without vibrators)
  double wall_height = 0.0;         // m
  double half_width(double z, double B, double alpha) const;
};

// True if a particle centred at (x, z) in the x-z plane, or at depth y in a 3D slab of depth W,
// has left the hopper other than through the orifice: behind a wedge wall between the orifice
// level and the wall top (over the top, or through a wall), or out of the slab.
bool escaped_hopper(const Scene& scene, double wall_height, double x, double y, double z);

// Vibrators of the scene: centred R_vib - A outside each wall, level with the point of the wall
// at height h above the orifice.
std::vector<Vibrator> vibrators_of(const Scene& scene);

HopperGeometry hopper_geometry(const Scene& scene, double wall_height);

// The fill (paper section 3.2, Fig 5): particles are added in rows at the top of the hopper and
// fall in; a new row enters once the previous one has cleared the insertion band. Diameters come
// from the truncated normal distribution, positions are jittered and colours drawn at random.
struct FillRow {
  std::vector<double> x, y;  // centres, m (y = 0 in 2D); all at the insertion height
  std::vector<double> radius;
  std::vector<std::uint8_t> colour;
};
struct Fill {
  std::vector<FillRow> rows;
  double insert_z = 0.0;      // height of the row centres, m
  double row_spacing = 0.0;   // the previous row must be this far below insert_z, m
  double insert_speed = 0.1;  // downward speed given to a new row, m/s
  double wall_height = 0.0;   // m
};
Fill plan_fill(const Scene& scene);

template <int Dim>
struct RunHooks {
  std::vector<double> snapshot_times;  // s
  std::function<void(const System<Dim>&, const HopperGeometry&)> on_snapshot;
  std::function<void(double t, double fraction)> on_progress;  // every 16384 steps
};

// Builds the system of a scene at t = 0: walls, gate closed, no particles yet.
// The settings of the scene's System: its two contact laws (k_t and mu_wall derived as
// Scene says), cohesion range, skin, gravity, overlap bound and economy switches. The one way
// from a Scene to SystemSettings, for the run, the benchmarks and the tests.
SystemSettings system_settings(const Scene& scene, const Economies& economies = {});

template <int Dim>
System<Dim> build_system(const Scene& scene, HopperGeometry& geometry,
                         const Economies& economies = {});

// One run of the protocol as a copyable state machine: advance it in pieces, copy it at the
// moment vibration starts to share the filled, settled state between frequencies.
template <int Dim>
class HopperRun {
 public:
  // Validates the scene; t = 0, empty, gate closed. `economies`: work skipped (default: all that
  // changes nothing) and the single-precision experiment.
  explicit HopperRun(const Scene& scene, const Economies& economies = {});
  // Steps until simulation time t (or t_end, or the end of the run).
  void advance_to(double t, const RunHooks<Dim>& hooks = {});
  // Changes the vibration frequency; only before vibration starts (throws after).
  void set_frequency(double f);
  // From now on, the run stops at the first count where `e` rules its total discharge out
  // (early_stop.hpp); the result says so (stopped_early) and keeps its fraction at that time.
  void set_early_stop(const EarlyStop& e) { early_stop_ = e; }
  bool finished() const { return finished_; }
  double time() const { return sys_.time; }
  const System<Dim>& system() const { return sys_; }
  // Times the system's steps by phase from now on (System::phase_times).
  void set_profiling(bool on) { sys_.set_profiling(on); }
  // Threads inside each step from now on (the same result at any count).
  void set_threads(int threads) { sys_.set_threads(threads); }
  RunResult result() const;
  double wall_seconds() const { return wall_seconds_; }  // of every advance so far

 private:
  // A new particle's velocity: down at the fill's insertion speed.
  Vec<Dim> insert_velocity() const {
    Vec<Dim> v = Vec<Dim>::Zero();
    v[Space<Dim>::up] = -fill_.insert_speed;
    return v;
  }
  void insert_row();
  void insert_heap_row();
  void count(bool gate_open);  // escapes always; discharge once the gate is open

  Scene scene_;
  HopperGeometry geometry_;
  System<Dim> sys_;
  Fill fill_;
  std::size_t next_row_ = 0;
  std::vector<bool> placed_;  // which particles of the current fill row are in
  std::size_t heap_k_ = 0;    // placement heap: the next particle of the current plan row
  Random heap_rng_;           // placement heap: the rows' offsets and jitter
  int next_id_ = 0;
  long step_ = 0, total_steps_ = 0, open_step_ = 0;
  long next_fill_ = 0, next_count_ = 1;  // the next fill attempt and count, in their intervals
  double N_ = 1.0;
  double next_curve_ = 0.0;
  std::size_t next_snapshot_ = 0;
  double discharge_particle_steps_ = 0.0;
  std::vector<bool> escaped_ids_;  // by particle id, for runs that keep discharged particles
  double first_escape_ = -1.0;     // s
  double wall_seconds_ = 0.0, discharge_seconds_ = 0.0;
  bool finished_ = false;
  std::optional<EarlyStop> early_stop_;
  RunResult r_;
};

// Runs the protocol of a scene (validated first).
template <int Dim>
RunResult run_hopper(const Scene& scene, const RunHooks<Dim>& hooks = {},
                     const Economies& economies = {});

// Dispatches on scene.dim.
RunResult run_scene(const Scene& scene, const Economies& economies = {});

}  // namespace hopperflow::dem
