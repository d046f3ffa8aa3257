// Where a System's steps spend their time, by phase, for `hopperflow bench profile`
// (docs/performance.md). Off by default; on, it costs two clock reads per phase and step.
#pragma once

#include <chrono>

namespace hopperflow::dem {

// Wall-clock seconds accumulated in each phase since profiling was switched on.
struct PhaseTimes {
  double rebuild = 0.0;    // neighbour, wall-contact lists and history carried over
  double predict = 0.0;    // the velocities at the force time, and the forces cleared
  double pairs = 0.0;      // particle-particle contacts
  double segments = 0.0;   // wedge walls and the gate
  double vibrators = 0.0;  // vibrator discs
  double planes = 0.0;     // front and back planes (3D)
  double integrate = 0.0;  // leap-frog update and the half-skin check
  long steps = 0;
  long rebuilds = 0;
  double particle_steps = 0.0;  // particles, summed over steps
  double pair_entries = 0.0;    // pair-list entries, summed over steps
  double total() const {
    return rebuild + predict + pairs + segments + vibrators + planes + integrate;
  }
};

// Lap timer: lap() returns the seconds since the previous lap (or start), 0 when off.
class PhaseClock {
 public:
  using Clock = std::chrono::steady_clock;
  explicit PhaseClock(bool on) : on_(on) {
    if (on_) last_ = Clock::now();
  }
  double lap() {
    if (!on_) return 0.0;
    const Clock::time_point now = Clock::now();
    const double s = std::chrono::duration<double>(now - last_).count();
    last_ = now;
    return s;
  }

 private:
  bool on_;
  Clock::time_point last_{};
};

}  // namespace hopperflow::dem
