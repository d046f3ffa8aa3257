// Binary impacts simulated with the System: the restitution and contact time the integrator
// actually produces at a given step, for the validation tests and `hopperflow bench accuracy`.
#pragma once

#include "dem/system.hpp"

namespace hopperflow::dem {

struct Impact {
  double restitution = 0.0;
  double contact_time = 0.0;  // s
};

// Two equal spheres (radius r, density rho) approach head-on at speed v each, without gravity or
// cohesion, under `settings`' particle law; e is the ratio of separation to approach speed.
inline Impact pair_impact(SystemSettings settings, double r, double rho, double v, double dt) {
  settings.g = 0.0;
  settings.particle_law.k_na = 0.0;
  System<2> sys(settings);
  sys.particles.add(0, Vec<2>(-r - 1e-7, 0.0), r, rho, 0);
  sys.particles.add(1, Vec<2>(r + 1e-7, 0.0), r, rho, 1);
  sys.particles.v[0] = Vec<2>(v, 0.0);
  sys.particles.v[1] = Vec<2>(-v, 0.0);
  double t_in = -1.0, t_out = -1.0;
  for (int k = 0; k < 2000000 && t_out < 0.0; ++k) {
    sys.step(dt);
    const double gap = sys.particles.x[1].x() - sys.particles.x[0].x() - 2 * r;
    if (t_in < 0.0 && gap < 0.0) t_in = sys.time;
    if (t_in >= 0.0 && gap >= 0.0) t_out = sys.time;
  }
  return {(sys.particles.v[1].x() - sys.particles.v[0].x()) / (2 * v), t_out - t_in};
}

}  // namespace hopperflow::dem
