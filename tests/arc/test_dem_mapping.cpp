// Scaling the stress-arc model to the DEM hopper (SPEC section 2).
#include <catch2/catch.hpp>
#include <cmath>
#include <numbers>

#include "arc/dem_mapping.hpp"

using namespace hopperflow::arc;

namespace {
// The paper's 2D DEM hopper (Table 2), in D.
DemHopperGeometry paper_2d() {
  DemHopperGeometry g;
  g.alpha = 30.0 * std::numbers::pi / 180.0;
  g.dim = 2;
  g.N = 500;
  g.d_mean = 0.95;
  g.W = 5.0;
  g.packing = 0.80;
  g.R_vib = 1.0;
  g.A = 0.3;
  return g;
}
DemMaterial paper_material() {
  DemMaterial m;
  m.phi = m.phi_w = std::atan(0.53);
  m.rho_b = 480.0;
  return m;
}
}  // namespace

TEST_CASE("fill height holds the particles' area at the packing fraction", "[arc][dem]") {
  const DemHopperGeometry g = paper_2d();
  const double B = 12.0, z = fill_height(g, B);
  const double area = B * z + z * z * std::tan(g.alpha);
  CHECK(area * g.packing == Approx(g.N * std::numbers::pi * 0.95 * 0.95 / 4).epsilon(1e-12));
}

TEST_CASE("vibrated section is the chord of the largest vibrator circle", "[arc][dem]") {
  const DemHopperGeometry g = paper_2d();
  const VibratedSection s = vibrated_section(g, 12.0, 6.0);
  const double centre = 12.0 / (2 * std::tan(g.alpha)) + 6.0;
  // chord half-length 2 sqrt(R A) = 2 sqrt(0.3) = 1.0954 D along the wall, times cos 30.
  CHECK((s.x_top - s.x_bottom) / 2 == Approx(1.095445 * std::cos(g.alpha)).epsilon(1e-6));
  CHECK((s.x_top + s.x_bottom) / 2 == Approx(centre));
}

TEST_CASE("calibrated T makes the calibration outlet exactly critical", "[arc][dem]") {
  const DemHopperGeometry g = paper_2d();
  const DemMaterial m = paper_material();
  const double T = calibrate_dem_T(g, m, 18.0);
  CHECK(T > 0.0);
  CHECK(predict_cell(g, m, T, 18.0, 6.0).flows_still);
  CHECK_FALSE(predict_cell(g, m, T, 14.0, 6.0).flows_still);
  CHECK_FALSE(predict_cell(g, m, T, 10.0, 6.0).flows_still);
}

TEST_CASE("vibration below the critical arch leaves it in place, at the arch lowers it",
          "[arc][dem]") {
  const DemHopperGeometry g = paper_2d();
  const DemMaterial m = paper_material();
  const double T = calibrate_dem_T(g, m, 18.0);
  // B = 14 D: the orifice is 12.1 D above the apex and the passive arch about 16 D.
  const DemCellPrediction low = predict_cell(g, m, T, 14.0, 0.0);
  REQUIRE(low.section.x_top < low.x_crit_still);
  CHECK(low.x_crit_vibrated == Approx(low.x_crit_still).epsilon(1e-8));  // as Table 1 vib4
  const DemCellPrediction at = predict_cell(g, m, T, 14.0, 4.5);
  REQUIRE(at.section.x_bottom < at.x_crit_still);
  REQUIRE(at.section.x_top > at.x_crit_still);
  CHECK(at.x_crit_vibrated < at.x_crit_still - 0.5);  // as Table 1 vib2
}

TEST_CASE("DEM mapping refuses meaningless geometry", "[arc][dem][errors]") {
  DemHopperGeometry g = paper_2d();
  g.A = 1.5;  // larger than R_vib
  CHECK_THROWS_WITH(fill_height(g, 12.0), Catch::Contains("A"));
  g = paper_2d();
  CHECK_THROWS_WITH(fill_height(g, -1.0), Catch::Contains("B"));
  CHECK_THROWS_WITH(predict_cell(g, paper_material(), 1.0, 12.0, 500.0),
                    Catch::Contains("above the fill"));
}
