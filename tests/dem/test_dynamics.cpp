// Rigid-body dynamics the contact law must reproduce: rolling without slipping, and the angular
// momentum of a free cohesive cluster. Each fails on a wrong torque sign, arm or inertia.
#include <catch2/catch.hpp>
#include <cmath>
#include <numbers>

#include "dem/hopper.hpp"
#include "dem/random.hpp"
#include "dem/system.hpp"

using namespace hopperflow::dem;

namespace {

constexpr double kR = 0.475e-4;  // m
constexpr double kRho = 900.0;   // kg/m^3

// y component (2D) or vector (3D) of r x (m v) + I omega, summed over the particles.
template <int Dim>
typename Space<Dim>::Spin angular_momentum(const Particles<Dim>& p) {
  typename Space<Dim>::Spin L = Space<Dim>::zero_spin();
  for (std::size_t i = 0; i < p.size(); ++i)
    L += Space<Dim>::torque(p.x[i], p.v[i]) / p.inv_mass[i] + p.omega[i] / p.inv_inertia[i];
  return L;
}

template <int Dim>
double along_slope_acceleration(double theta) {
  SystemSettings set = system_settings(Scene{});  // the paper's law: k_n 10, k_t 2/7 k_n, mu 0.53
  System<Dim> sys(set);
  // An incline through the origin falling towards +x; the sphere rests on it, touching.
  const Vec2 down_slope(std::cos(theta), -std::sin(theta)),
      normal(std::sin(theta), std::cos(theta));
  sys.add_segment({-2e-3 * down_slope, 2e-3 * down_slope});
  const Vec2 c = kR * normal;
  sys.add_particle(0, make_vec<Dim>(c.x(), 0.0, c.y()), kR, kRho, 0);
  auto speed = [&] {
    return Vec2(sys.particles().v[0][0], sys.particles().v[0][Space<Dim>::up]).dot(down_slope);
  };
  while (sys.time < 2e-3 - 1e-9) sys.step(1e-6);
  const double t1 = sys.time, v1 = speed();
  while (sys.time < 12e-3 - 1e-9) sys.step(1e-6);
  return (speed() - v1) / (sys.time - t1);
}

}  // namespace

TEMPLATE_TEST_CASE_SIG(
    "a sphere rolling without slipping down an incline accelerates at 5/7 g sin(theta)",
    "[dem][dynamics]", ((int Dim), Dim), 2, 3) {
  for (double degrees : {10.0, 25.0}) {  // tan(theta) < 7/2 mu: rolling, no slip
    const double theta = degrees * std::numbers::pi / 180.0;
    INFO(Dim << "D, " << degrees << " degrees");
    CHECK(along_slope_acceleration<Dim>(theta) ==
          Approx(5.0 / 7.0 * 9.81 * std::sin(theta)).epsilon(0.005));
  }
}

TEMPLATE_TEST_CASE_SIG(
    "contact forces and torques conserve the angular momentum of a free cohesive cluster",
    "[dem][dynamics]", ((int Dim), Dim), 2, 3) {
  SystemSettings set = system_settings(Scene{});
  set.g = 0.0;
  System<Dim> sys(set);
  // Seven spheres in touch, away from the origin, tumbling and spinning: friction, damping and
  // cohesion all act.
  Random rng(7);
  const Vec<Dim> centre = make_vec<Dim>(3e-4, 1e-4, 2e-4);
  Particles<Dim> cluster;
  for (int k = 0; k < 7; ++k) {
    const double a = 2.0 * std::numbers::pi * k / 6.0;
    const Vec<Dim> at =
        k == 0
            ? centre
            : Vec<Dim>(centre + make_vec<Dim>(1.98 * kR * std::cos(a), 0.3 * kR * std::sin(3 * a),
                                              1.98 * kR * std::sin(a)));
    cluster.add(k, at, kR * (1.0 - 0.02 * k), kRho, 0);
    cluster.v.back() =
        make_vec<Dim>(rng.uniform(-0.01, 0.01), rng.uniform(-0.01, 0.01), rng.uniform(-0.01, 0.01));
    if constexpr (Dim == 2)
      cluster.omega.back() = rng.uniform(-300.0, 300.0);
    else
      cluster.omega.back() = Vec<3>(rng.uniform(-300.0, 300.0), rng.uniform(-300.0, 300.0),
                                    rng.uniform(-300.0, 300.0));
  }
  sys.add_particles(cluster);
  const auto L0 = angular_momentum(sys.particles());
  const double E0 = sys.kinetic_energy();
  double scale = 0.0;  // the size of the terms summed
  for (std::size_t i = 0; i < sys.particles().size(); ++i)
    scale +=
        std::sqrt(Space<Dim>::norm2(Space<Dim>::torque(sys.particles().x[i], sys.particles().v[i]) /
                                    sys.particles().inv_mass[i])) +
        std::sqrt(Space<Dim>::norm2(sys.particles().omega[i] / sys.particles().inv_inertia[i]));
  double worst = 0.0;
  for (int k = 0; k < 20000; ++k) {
    sys.step(1e-6);
    worst = std::max(worst, std::sqrt(Space<Dim>::norm2(angular_momentum(sys.particles()) - L0)));
  }
  CHECK(worst < 1e-12 * scale);
  // The particles did interact: contacts dissipated energy, and angular momentum moved between
  // spins and orbits.
  CHECK(sys.kinetic_energy() < 0.9 * E0);
}
