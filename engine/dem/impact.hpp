// Head-on impacts simulated with the System: the restitution and contact time the integrator
// actually produces at a given step, for the validation tests and `hopperflow bench impact`.
//
// A discrete step sees a contact begin at some fraction of a step (the phase), and e depends on
// it; the flow samples every phase, so the measure is e over evenly spread phases: its mean and
// its range.
#pragma once

#include <algorithm>

#include "dem/system.hpp"

namespace hopperflow::dem {

struct Impact {
  double restitution = 0.0;
  double contact_time = 0.0;  // s
};

namespace detail {

// Steps until the gap reopens; gap() and e() read the system.
template <class Gap, class Restitution>
Impact run_impact(System<2>& sys, double dt, Gap&& gap, Restitution&& e) {
  double t_in = -1.0, t_out = -1.0;
  for (int k = 0; k < 2000000 && t_out < 0.0; ++k) {
    sys.step(dt);
    if (t_in < 0.0 && gap() < 0.0) t_in = sys.time;
    if (t_in >= 0.0 && gap() >= 0.0) t_out = sys.time;
  }
  return {e(), t_out - t_in};
}

}  // namespace detail

// Two equal spheres (radius r, density rho) approach head-on at speed v each, without gravity or
// cohesion, under `settings`' particle law; they touch after (1 + phase) steps, phase in [0, 1).
// e is the ratio of separation to approach speed.
inline Impact pair_impact(SystemSettings settings, double r, double rho, double v, double dt,
                          double phase = 0.0) {
  settings.g = 0.0;
  settings.particle_law.k_na = 0.0;
  System<2> sys(settings);
  const double gap = v * dt * (1.0 + phase);  // each side
  sys.add_particle(0, Vec<2>(-r - gap, 0.0), r, rho, 0);
  sys.add_particle(1, Vec<2>(r + gap, 0.0), r, rho, 1);
  sys.set_velocity(0, Vec<2>(v, 0.0));
  sys.set_velocity(1, Vec<2>(-v, 0.0));
  const auto& p = sys.particles();
  return detail::run_impact(
      sys, dt, [&] { return p.x[1].x() - p.x[0].x() - 2 * r; },
      [&] { return (p.v[1].x() - p.v[0].x()) / (2 * v); });
}

// One sphere hits a flat wall (a segment along z = 0) head-on at speed v, under `settings`' wall
// law, without gravity; it touches after (1 + phase) steps.
inline Impact wall_impact(SystemSettings settings, double r, double rho, double v, double dt,
                          double phase = 0.0) {
  settings.g = 0.0;
  System<2> sys(settings);
  sys.add_segment({Vec2(-1e-3, 0.0), Vec2(1e-3, 0.0)});
  sys.add_particle(0, Vec<2>(0.0, r + v * dt * (1.0 + phase)), r, rho, 0);
  sys.set_velocity(0, Vec<2>(0.0, -v));
  const auto& p = sys.particles();
  return detail::run_impact(
      sys, dt, [&] { return p.x[0].y() - r; }, [&] { return p.v[0].y() / v; });
}

// e and contact time over `phases` evenly spread phases: mean, lowest and highest.
struct ImpactSpread {
  Impact mean, low, high;
};

template <class OneImpact>
ImpactSpread over_phases(OneImpact&& impact, int phases = 64) {
  ImpactSpread s;
  s.low = {1e300, 1e300};
  s.high = {-1e300, -1e300};
  for (int k = 0; k < phases; ++k) {
    const Impact im = impact((k + 0.5) / phases);
    s.mean.restitution += im.restitution / phases;
    s.mean.contact_time += im.contact_time / phases;
    s.low = {std::min(s.low.restitution, im.restitution),
             std::min(s.low.contact_time, im.contact_time)};
    s.high = {std::max(s.high.restitution, im.restitution),
              std::max(s.high.contact_time, im.contact_time)};
  }
  return s;
}

}  // namespace hopperflow::dem
