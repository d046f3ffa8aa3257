// The contact law (eqs 13-16) and the integrator against analytic oracles.
#include <catch2/catch.hpp>
#include <cmath>
#include <numbers>

#include "dem/contact_law.hpp"
#include "dem/hopper.hpp"
#include "dem/impact.hpp"
#include "dem/scene.hpp"
#include "dem/system.hpp"

using namespace hopperflow::dem;

namespace {

constexpr double kR = 0.475e-4;  // radius of a mean particle, m
constexpr double kRho = 900.0;

double sphere_mass(double r) {
  return kRho * 4.0 / 3.0 * std::numbers::pi * r * r * r;
}

SystemSettings no_gravity(double k_na = 0.0, double c_n = 5e-5, double mu = 0.53) {
  SystemSettings s = system_settings(Scene{});
  s.particle_law = {10.0, k_na, c_n, 20.0 / 7.0, mu};
  s.wall_law = {10.0, 0.0, c_n, 20.0 / 7.0, mu};
  s.g = 0.0;
  return s;
}

// Two equal particles approach head-on at speed v each; returns e and the contact duration.
Impact pair_impact(double v, double dt) {
  return hopperflow::dem::pair_impact(no_gravity(), kR, kRho, v, dt);
}

// One particle hits a flat wall (segment along z = 0) at speed v.
Impact wall_impact(double v, double dt) {
  return hopperflow::dem::wall_impact(no_gravity(), kR, kRho, v, dt);
}

}  // namespace

TEST_CASE("paper's parameters give e = 0.12 particle-particle and 0.26 particle-wall",
          "[dem][law]") {
  const double m = sphere_mass(kR);
  const SpringDashpot pp = spring_dashpot(10.0, 5e-5, m / 2);
  const SpringDashpot pw = spring_dashpot(10.0, 5e-5, m);
  CHECK(pp.restitution == Approx(0.12).margin(0.01));
  CHECK(pw.restitution == Approx(0.26).margin(0.01));
  CHECK(pp.contact_time == Approx(17e-6).margin(1e-6));
}

TEST_CASE("pair impact: restitution and contact time match the linear spring-dashpot",
          "[dem][law]") {
  const double m = sphere_mass(kR);
  const SpringDashpot oracle = spring_dashpot(10.0, 5e-5, m / 2);
  const Impact measured = pair_impact(0.1, 1e-8);
  CHECK(measured.restitution == Approx(oracle.restitution).epsilon(0.01));
  CHECK(measured.contact_time == Approx(oracle.contact_time).epsilon(0.01));
  // The production step (1 us, 17 steps per contact): the dashpot sees the velocity of the force
  // time and only the touching part of a step, so e over the phases of contact onset is within
  // 2 % (a half-step-old velocity made it 18 % low) and within 12 % at 2 us (37 % low before).
  auto spread = [&](double dt) {
    return over_phases([&](double phase) {
      return hopperflow::dem::pair_impact(no_gravity(), kR, kRho, 0.1, dt, phase);
    });
  };
  const ImpactSpread production = spread(1e-6);
  CHECK(production.mean.restitution == Approx(oracle.restitution).epsilon(0.02));
  CHECK(production.low.restitution > 0.9 * oracle.restitution);
  CHECK(production.high.restitution < 1.1 * oracle.restitution);
  CHECK(production.mean.contact_time == Approx(oracle.contact_time).epsilon(0.03));
  CHECK(spread(2e-6).mean.restitution == Approx(oracle.restitution).epsilon(0.12));
}

TEST_CASE("the contact law in single precision gives the double-precision impact to float accuracy",
          "[dem][law][float]") {
  SystemSettings single = no_gravity();
  single.economies.single_precision_contacts = true;
  const Impact d = pair_impact(0.1, 1e-6);
  const Impact f = hopperflow::dem::pair_impact(single, kR, kRho, 0.1, 1e-6);
  CHECK(f.restitution == Approx(d.restitution).epsilon(1e-4));
  CHECK(f.contact_time == Approx(d.contact_time).epsilon(1e-9));
  CHECK(f.restitution != d.restitution);  // it really ran in float
}

TEST_CASE("wall impact: restitution and contact time match the linear spring-dashpot",
          "[dem][law]") {
  const SpringDashpot oracle = spring_dashpot(10.0, 5e-5, sphere_mass(kR));
  const Impact measured = wall_impact(0.1, 1e-8);
  CHECK(measured.restitution == Approx(oracle.restitution).epsilon(0.01));
  CHECK(measured.contact_time == Approx(oracle.contact_time).epsilon(0.01));
  auto spread = [&](double dt) {
    return over_phases([&](double phase) {
      return hopperflow::dem::wall_impact(no_gravity(), kR, kRho, 0.1, dt, phase);
    });
  };
  CHECK(spread(1e-6).mean.restitution == Approx(oracle.restitution).epsilon(0.02));
  CHECK(spread(2e-6).mean.restitution == Approx(oracle.restitution).epsilon(0.10));
}

TEST_CASE("cohesion: pull-off force is k_na r_c and vanishes at a gap of r_c",
          "[dem][law][cohesion]") {
  const ContactLaw law{10.0, 0.25, 5e-5, 20.0 / 7.0, 0.53};
  const double r_c = 0.01 * kR;
  ContactGeometry<2> g{Vec<2>(1.0, 0.0), 0.0, r_c, Vec<2>::Zero(), 0.0};
  Vec<2> hist = Vec<2>::Zero();
  // Touching: all attraction, no spring.
  CHECK(contact_force<true>(law, g, 1e-6, hist).total().x() == Approx(-0.25 * r_c).epsilon(1e-12));
  CHECK(0.25 * r_c == Approx(1.19e-7).epsilon(0.01));  // SPEC: ~1.2e-7 N, the paper's 0.011 dyne
  g.delta = -0.5 * r_c;
  CHECK(contact_force<true>(law, g, 1e-6, hist).total().x() == Approx(-0.125 * r_c).epsilon(1e-12));
  g.delta = -r_c * 1.0001;
  CHECK(contact_force<true>(law, g, 1e-6, hist).total().x() == 0.0);
  // The most tensile force over the whole range is the pull-off force.
  double most = 0.0;
  for (double d = -1.2 * r_c; d < 2 * r_c; d += r_c / 1000) {
    g.delta = d;
    most = std::min(most, contact_force<true>(law, g, 1e-6, hist).total().x());
  }
  CHECK(-most == Approx(0.25 * r_c).epsilon(1e-3));
  // Without cohesion compiled in there is no attraction at all.
  g.delta = 0.0;
  CHECK(contact_force<false>(law, g, 1e-6, hist).total().x() == 0.0);
}

TEST_CASE("cohesion: a resting pair settles at the equilibrium overlap k_na r_c / (k_n - k_na)",
          "[dem][law][cohesion]") {
  System<2> sys(no_gravity(0.25));
  sys.add_particle(0, Vec<2>(-kR, 0.0), kR, kRho, 0);
  sys.add_particle(1, Vec<2>(kR, 0.0), kR, kRho, 1);
  for (int k = 0; k < 20000; ++k) sys.step(1e-6);
  const double overlap = 2 * kR - (sys.particles().x[1] - sys.particles().x[0]).norm();
  const double r_c = 0.01 * kR;
  CHECK(overlap == Approx(0.25 * r_c / (10.0 - 0.25)).epsilon(1e-4));
  CHECK(sys.particles().v[0].norm() < 1e-9);
}

TEST_CASE("tangential spring is capped at mu F_ne and its displacement rewritten to the cap",
          "[dem][law][friction]") {
  const ContactLaw law{10.0, 0.25, 5e-5, 20.0 / 7.0, 0.53};
  const double delta = 1e-7;
  ContactGeometry<3> g{Vec<3>(0, 0, 1), delta, 0.01 * kR, Vec<3>(0.3, 0.0, 0.0), 0.0};
  Vec<3> hist = Vec<3>::Zero();
  // Sticking: small displacement, spring force k_t v dt.
  ContactForce<3> f = contact_force<true>(law, g, 1e-9, hist);
  CHECK(f.tangential.x() == Approx(-law.k_t * 0.3e-9).epsilon(1e-12));
  // Sliding: the cap is on the elastic normal force only (eq 16), not the net normal force.
  for (int k = 0; k < 1000; ++k) f = contact_force<true>(law, g, 1e-6, hist);
  const double cap = law.mu * law.k_n * delta;
  CHECK(f.tangential.norm() == Approx(cap).epsilon(1e-12));
  CHECK(hist.norm() == Approx(cap / law.k_t).epsilon(1e-12));
  CHECK(f.tangential.dot(g.v_rel) < 0.0);
  // Separation erases the history.
  g.delta = -1e-9;
  contact_force<true>(law, g, 1e-6, hist);
  CHECK(hist.norm() == 0.0);
}

TEST_CASE("tangential history is rotated into the new tangent plane with its length kept",
          "[dem][law][friction]") {
  const ContactLaw law{10.0, 0.0, 0.0, 20.0 / 7.0, 100.0};
  const Vec<3> n = Vec<3>(0.0, 0.6, 0.8);
  ContactGeometry<3> g{n, 1e-7, 0.0, Vec<3>::Zero(), 0.0};
  Vec<3> hist(1e-8, 0.0, 1e-8);  // partly along the new normal
  const double before = hist.norm();
  contact_force<false>(law, g, 1e-6, hist);
  CHECK(std::abs(hist.dot(n)) < 1e-20);
  CHECK(hist.norm() == Approx(before).epsilon(1e-12));
}

TEST_CASE("Newton's third law: pair forces sum to zero", "[dem][law]") {
  System<3> sys(no_gravity(0.25));
  // A compressed cluster: every particle overlaps some others.
  int id = 0;
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b)
      for (int c = 0; c < 3; ++c)
        sys.add_particle(id++,
                         Vec<3>(a * 1.9 * kR + 1e-7 * b, b * 1.9 * kR, c * 1.9 * kR + 3e-7 * a), kR,
                         kRho, 0);
  for (std::size_t i = 0; i < sys.particles().size(); ++i)
    sys.set_velocity(i, Vec<3>(0.01 * (i % 3), -0.02 * (i % 2), 0.0));
  sys.step(1e-6);
  sys.step(1e-6);  // with tangential history
  // After the step, momentum changed only through internal forces: sum m dv = 0.
  Vec<3> total = Vec<3>::Zero(), max_f = Vec<3>::Zero();
  for (std::size_t i = 0; i < sys.particles().size(); ++i) {
    total += sys.particles().force[i];
    max_f = max_f.cwiseMax(sys.particles().force[i].cwiseAbs());
  }
  REQUIRE(max_f.norm() > 1e-7);
  CHECK(total.norm() < 1e-12 * max_f.norm() * sys.particles().size());
}

TEST_CASE("energy is conserved without damping or friction (drift below 0.5 % over 2e4 steps)",
          "[dem][law][energy]") {
  SystemSettings set = no_gravity(0.0, 0.0, 0.0);
  set.g = 9.81;
  System<2> sys(set);
  const double L = 10 * kR;
  sys.add_segment({Vec2(-L, 0), Vec2(L, 0)});
  sys.add_segment({Vec2(-L, 0), Vec2(-L, 4 * L)});
  sys.add_segment({Vec2(L, 0), Vec2(L, 4 * L)});
  int id = 0;
  for (int a = 0; a < 6; ++a)
    for (int b = 0; b < 6; ++b)
      sys.add_particle(id++, Vec<2>(-L + 2.5 * kR + a * 3.1 * kR, kR * (2 + 3.1 * b)), kR, kRho, 0);
  for (std::size_t i = 0; i < sys.particles().size(); ++i)
    sys.set_velocity(i, Vec<2>(0.05 * std::sin(i), 0.05 * std::cos(3.0 * i)));
  auto energy = [&] {
    const auto& p = sys.particles();
    double e = 0.0;
    for (std::size_t i = 0; i < p.size(); ++i) {
      e += 0.5 * p.v[i].squaredNorm() / p.inv_mass[i] + p.x[i].y() * 9.81 / p.inv_mass[i];
      for (std::size_t j = i + 1; j < p.size(); ++j) {
        const double d = 2 * kR - (p.x[i] - p.x[j]).norm();
        if (d > 0) e += 0.5 * 10.0 * d * d;
      }
      const double walls[3] = {p.x[i].y(), p.x[i].x() + L, L - p.x[i].x()};
      for (double w : walls)
        if (w < kR) e += 0.5 * 10.0 * (kR - w) * (kR - w);
    }
    return e;
  };
  const double dt = 2e-7;
  const double e0 = energy();
  double worst = 0.0;
  for (int k = 0; k < 20000; ++k) {
    sys.step(dt);
    worst = std::max(worst, std::abs(energy() - e0) / e0);
  }
  INFO("largest relative energy error " << worst);
  CHECK(worst < 5e-3);
}

TEST_CASE("friction: a non-rotating particle sticks on an incline below atan(mu) and slides above",
          "[dem][law][friction]") {
  const double mu = 0.53;
  for (double offset_deg : {-3.0, 3.0}) {
    const double theta = std::atan(mu) + offset_deg * std::numbers::pi / 180.0;
    SystemSettings set = no_gravity(0.0, 5e-5, mu);
    set.g = 9.81;
    System<2> sys(set);
    // An incline through the origin at theta, rising to +x.
    const Vec2 dir(std::cos(theta), std::sin(theta));
    sys.add_segment({Vec2(-1e-2 * dir), Vec2(1e-2 * dir)});
    const Vec2 normal(-std::sin(theta), std::cos(theta));
    const Vec2 start = (kR - 1e-8) * normal;
    Particles<2> slider;
    slider.add(0, Vec<2>(start.x(), start.y()), kR, kRho, 0);
    slider.inv_inertia[0] = 0.0;  // no rolling: isolate the Coulomb slider
    sys.add_particles(slider);
    for (int k = 0; k < 20000; ++k) sys.step(1e-6);  // settle, 20 ms
    const double s0 = Vec2(sys.particles().x[0].x(), sys.particles().x[0].y()).dot(dir);
    for (int k = 0; k < 20000; ++k) sys.step(1e-6);
    const double s1 = Vec2(sys.particles().x[0].x(), sys.particles().x[0].y()).dot(dir);
    INFO("theta - atan(mu) = " << offset_deg << " deg, moved " << (s1 - s0) << " m");
    if (offset_deg < 0) {
      CHECK(std::abs(s1 - s0) < 1e-9);
    } else {
      // Sliding: down the incline with a = g (sin theta - mu cos theta).
      const double a = 9.81 * (std::sin(theta) - mu * std::cos(theta));
      const double v = -Vec2(sys.particles().v[0].x(), sys.particles().v[0].y()).dot(dir);
      CHECK(s1 < s0);
      CHECK(v == Approx(a * 0.04).epsilon(0.05));
    }
  }
}

TEST_CASE("a dt above the stability estimate is refused with the estimate in the message",
          "[dem][stability]") {
  Scene s;
  const double estimate = stable_time_step(s);
  CHECK(estimate > 2.9e-6);  // 0.72 / omega0 for the lightest pair (linear analysis, 2.99 us)
  CHECK(estimate < 3.1e-6);
  // The limit is the integrator's: at it no impact of the lightest pair gains energy, well past
  // it one does.
  auto worst_e = [&](double dt) {
    return over_phases([&](double phase) {
             return hopperflow::dem::pair_impact(no_gravity(), 0.5 * s.d_min, s.rho, 0.1, dt,
                                                 phase);
           })
        .high.restitution;
  };
  CHECK(worst_e(estimate) < 1.0);
  CHECK(worst_e(1.5 * estimate) > 1.0);
  s.dt = 2.0 * estimate;
  CHECK_THROWS_WITH(validate(s), Catch::Contains("dt") && Catch::Contains("stability estimate"));
  s.force_dt = true;
  CHECK_NOTHROW(validate(s));
}
