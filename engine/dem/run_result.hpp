// What a hopper run reports (dem::run_hopper, the JSON of `hopperflow run`, the sweep database):
// its status, counts, times, cost and discharge curve. Apart from the engine, so that what stores
// or prints results does not compile the DEM system.
#pragma once

#include <optional>
#include <ostream>
#include <string>
#include <vector>

namespace hopperflow::dem {

struct CurvePoint {
  double t = 0.0;               // s
  double fraction = 0.0;        // discharged fraction
  double kinetic_energy = 0.0;  // J
};

// How a run ended: ok; unstable (an overlap past the bound or a non-finite state: its numbers
// are not a result); escaped (particles left the hopper other than through the orifice). Text
// only at the edges (JSON, the database): to_string and run_status_from.
enum class RunStatus { ok, unstable, escaped };
const char* to_string(RunStatus status);
// Throws std::invalid_argument for any other text.
RunStatus run_status_from(const std::string& text);
inline std::ostream& operator<<(std::ostream& o, RunStatus s) {
  return o << to_string(s);
}

struct RunResult {
  RunStatus status = RunStatus::ok;
  std::string diagnostic;  // for unstable runs: what, when, which particle, value; for escapes: how
                           // many, first when
  int escaped = 0;  // particles that left the hopper over or through a wall (never discharged)
  int dim = 2;
  int N = 0;
  int discharged = 0;
  double discharged_fraction = 0.0;
  std::optional<double> t10, t50, t90;  // s, absolute simulation time
  double max_overlap_ratio = 0.0;       // largest overlap / radius seen (paper's ContactMax)
  double t_stop = 0.0;  // s: t_end, or earlier if everything left, unstable or stopped early
  // The vibration (SPEC section 7; all 0 when f or A is 0): intensity Gamma = A (2 pi f)^2 / g,
  // the surface's peak speed 2 pi A f (m/s), and the cycles run, f (t_stop - t_vib) from t_vib on.
  double gamma = 0.0;
  double peak_speed = 0.0;
  double cycles = 0.0;
  bool stopped_early = false;  // total discharge ruled out (HopperRun::set_early_stop)
  long steps = 0;
  double particle_steps = 0.0;
  double wall_seconds = 0.0;  // including any shared (checkpointed) part
  // A run continued from a fill shared with other runs (a sweep's replicate at t_vib): the part
  // of wall_seconds that fill took, and whether this run made it (the batch pays it once, there).
  double shared_fill_seconds = 0.0;
  bool made_shared_fill = false;
  double ns_per_particle_step = 0.0;
  double discharge_ns_per_particle_step = 0.0;  // from t_open on
  long rebuilds = 0;
  double wall_height = 0.0;          // m
  int N_requested = 0;               // N of the scene; N is what was filled by t_open
  bool fill_complete = true;         // every row was inserted before t_open
  bool fill_settled = true;          // complete, and max speed at t_open below kSettledSpeed
  double fill_max_speed = 0.0;       // m/s, at t_open
  double fill_kinetic_energy = 0.0;  // J, at t_open
  double kinetic_energy = 0.0;       // J, at the end
  std::vector<CurvePoint> curve;
};

// Speed below which the fill counts as settled when the gate opens, m/s: about what a particle
// gains falling 0.2 D.
inline constexpr double kSettledSpeed = 0.02;

}  // namespace hopperflow::dem
