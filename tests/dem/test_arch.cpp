// The arch measure (dem/arch.hpp): contact records that name their body, the support the walls
// and vibrators give, the gap to the vibrators and the lower surface, on arrangements with known
// answers and on a blocked bed.
#include <catch2/catch.hpp>
#include <cmath>

#include "dem/arch.hpp"
#include "dem/hopper.hpp"

using namespace hopperflow::dem;

TEST_CASE("contact records name the body touched and the particle", "[dem][arch]") {
  SystemSettings set = system_settings(Scene{});
  set.particle_law.k_na = 0.0;
  System<2> sys(set);
  sys.add_segment({Vec2(-1e-3, 0.0), Vec2(1e-3, 0.0)});
  for (int i = 0; i < 3; ++i)
    sys.add_particle(i, Vec<2>(0.0, 0.5e-4 + i * 1.0e-4), 0.5e-4, 900.0, 0);
  for (int k = 0; k < 20000; ++k) sys.step(1e-6);
  int on_floor = 0, pairs = 0;
  double up = 0.0;
  for (const auto& c : sys.contact_records()) {
    if (c.body == ContactBody::segment) {
      ++on_floor;
      CHECK(c.i == 0);  // the lowest particle
      CHECK(c.wall == 0);
      up += c.force[1];
    } else {
      CHECK(c.body == ContactBody::particle);
      ++pairs;
    }
  }
  CHECK(on_floor == 1);
  CHECK(pairs == 2);
  // At rest the floor holds the column's weight.
  const double weight =
      3 * 900.0 * std::numbers::pi * std::pow(0.5e-4, 2) * (4.0 / 3.0) * 0.5e-4 * set.g;
  CHECK(up == Approx(weight).epsilon(1e-3));
}

TEST_CASE("the gap to the vibrators and the lower surface of particles placed by hand",
          "[dem][arch]") {
  Scene s;
  s.B = 10e-4;
  s.h = 3e-4;
  const double D = s.d_max, r = 0.5e-4;
  System<2> sys(system_settings(s));
  // Half a diameter from each vibrator's innermost point at rest (A inside its wall at h).
  const Vec2 inward(-std::cos(s.alpha), std::sin(s.alpha));
  const Vec2 wall_point(0.5 * s.B + s.h * std::tan(s.alpha), s.h);
  const Vec2 right = wall_point + (s.A + r + 0.5 * D) * inward;
  sys.add_particle(0, Vec<2>(right.x(), right.y()), r, 900.0, 0);
  sys.add_particle(1, Vec<2>(-right.x(), right.y()), r, 900.0, 0);
  sys.add_particle(2, Vec<2>(0.05 * D, 2.0 * D), r, 900.0, 0);  // above the middle bin
  const ArchState a = measure_arch(sys, s);
  CHECK(a.vibrator_gap == Approx(0.5 * D).epsilon(1e-9));
  REQUIRE(a.profile.size() == 10);
  for (std::size_t b = 0; b < a.profile.size(); ++b) {
    INFO("bin " << b);
    if (b == 5)
      CHECK(a.profile[b] == Approx(1.5 * D).epsilon(1e-12));
    else
      CHECK(std::isnan(a.profile[b]));  // the two by the vibrators stand beyond the orifice
  }
  CHECK(a.particles == 3);
  CHECK(a.strong == 0);  // no contact
}

TEST_CASE("a blocked bed at t_vib rests on the walls and the vibrators, nothing else",
          "[dem][arch]") {
  Scene s;
  s.B = 10e-4;
  s.h = 0.0;
  s.f = 0.0;
  HopperRun<2> run(s);
  run.advance_to(s.t_vib);
  REQUIRE(run.result().discharged_fraction < 0.05);
  const ArchState a = measure_arch(run.system(), s);
  INFO("vibrators " << a.vibrator_support << ", walls " << a.wall_support);
  CHECK(a.vibrator_support > 0.02);
  CHECK(a.wall_support > 0.5);
  CHECK(a.vibrator_support + a.wall_support == Approx(1.0).margin(0.03));
  CHECK(a.vibrator_gap == 0.0);  // touching
  CHECK(a.strong == 20);
  CHECK(a.strong_median_height > 0.0);
  CHECK(a.particles > 400);
  REQUIRE(a.profile.size() == 10);
  for (double z : a.profile) CHECK(z == Approx(0.0).margin(1.5 * s.d_max));
}
