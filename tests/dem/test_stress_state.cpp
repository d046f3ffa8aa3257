// The force-orientation measure of the stress state on arrangements with known force directions.
#include <catch2/catch.hpp>

#include "dem/hopper.hpp"
#include "dem/stress_state.hpp"

using namespace hopperflow::dem;

TEST_CASE("a column resting on a floor carries vertical forces: active, 90 deg", "[dem][stress]") {
  SystemSettings set = system_settings(Scene{});
  set.particle_law.k_na = 0.0;
  System<2> sys(set);
  sys.add_segment({Vec2(-1e-3, 0.0), Vec2(1e-3, 0.0)});
  for (int i = 0; i < 6; ++i)
    sys.add_particle(i, Vec<2>(0.0, 0.5e-4 + i * 1.0e-4), 0.5e-4, 900.0, 0);
  for (int k = 0; k < 20000; ++k) sys.step(1e-6);
  const auto bands = force_orientation_bands(sys, 3e-4, 6e-4, 1.0);
  REQUIRE(bands.size() == 2);
  for (const ForceBand& b : bands) {
    CHECK(b.contacts > 0);
    CHECK(b.angle_deg == Approx(90.0).margin(1.0));
    CHECK(b.anisotropy == Approx(1.0).margin(0.02));
  }
}

TEST_CASE("a row squeezed between two walls carries horizontal forces: passive, 0 deg",
          "[dem][stress]") {
  SystemSettings set = system_settings(Scene{});
  set.particle_law.k_na = 0.0;
  set.g = 0.0;
  System<2> sys(set);
  // Five particles each overlapping its neighbours and the walls by 1e-8 m: a static, squeezed row.
  const double gap = 1e-4 - 1e-8, wall = 2 * gap + 0.5e-4 - 1e-8;
  sys.add_segment({Vec2(-wall, -1e-3), Vec2(-wall, 1e-3)});
  sys.add_segment({Vec2(wall, -1e-3), Vec2(wall, 1e-3)});
  for (int i = 0; i < 5; ++i) sys.add_particle(i, Vec<2>((i - 2) * gap, 1e-4), 0.5e-4, 900.0, 0);
  for (int k = 0; k < 100; ++k) sys.step(1e-6);
  const auto bands = force_orientation_bands(sys, 2e-4, 2e-4, 1.0);
  REQUIRE(bands.size() == 1);
  CHECK(bands[0].contacts > 0);
  CHECK(bands[0].angle_deg == Approx(0.0).margin(1.0));
}
