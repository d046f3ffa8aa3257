// Stress-arc model (paper section 2): eqs 1-12 against hand values and an independent ODE solve.
#include <catch2/catch.hpp>
#include <cmath>
#include <numbers>

#include "arc/stress_arc.hpp"

using namespace hopperflow::arc;
using Catch::Matchers::WithinRel;

namespace {
constexpr double kDeg = std::numbers::pi / 180.0;

Material table1_material(double rho_b = 850.0) {
  Material m;
  m.phi = 28.0 * kDeg;
  m.phi_w = 17.0 * kDeg;
  m.T = 2500.0;
  m.rho_b = rho_b;
  return m;
}

Hopper hopper(double H, std::vector<VibratedSection> vib = {}) {
  Hopper h;
  h.wedge = {45.0 * kDeg, H, 0.0};
  h.material = table1_material();
  h.vibrated = std::move(vib);
  return h;
}

// Independent oracle: integrate eq 8 as written, d(S R)/dx = -rho g dV/dx / sin(alpha + beta)
// + E cos(beta) / cos(alpha), with E from eq 9, dV/dx from a Simpson quadrature of eq 4 and
// classical RK4 in y = S R, from x_top (S = S_top) down to x.
double integrate_eq8(StressState state, const Material& m, double alpha, double x_top, double S_top,
                     double x, int steps) {
  const double b = beta(state, m.phi, m.phi_w);
  const double j = J(state, m.phi);
  const double A1 = a1(alpha, b), A2 = a2(alpha, b);
  double quad = 0.0;  // integral_0^{alpha+beta} (a1 + a2 cos eps) d eps, Simpson, 400 panels
  const int n = 400;
  const double de = (alpha + b) / n;
  for (int i = 0; i <= n; ++i)
    quad += (i == 0 || i == n ? 1 : (i % 2 ? 4 : 2)) * (A1 + A2 * std::cos(i * de));
  quad *= de / 3.0;
  auto rhs = [&](double xx, double y) {
    const double R = A1 * xx;
    const double S = y / R;
    const double E = j * S + (j - 1.0) * m.T;
    return -m.rho_b * m.g * R * quad / std::sin(alpha + b) + E * std::cos(b) / std::cos(alpha);
  };
  double y = S_top * A1 * x_top, xx = x_top;
  const double dx = (x_top - x) / steps;
  for (int i = 0; i < steps; ++i) {
    const double k1 = rhs(xx, y);
    const double k2 = rhs(xx - dx / 2, y - dx / 2 * k1);
    const double k3 = rhs(xx - dx / 2, y - dx / 2 * k2);
    const double k4 = rhs(xx - dx, y - dx * k3);
    y -= dx / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
    xx -= dx;
  }
  return y / (A1 * x);
}

}  // namespace

TEST_CASE("beta and J match hand values for phi = 28 deg, phi_w = 17 deg", "[arc]") {
  // By hand: sin 17 / sin 28 = 0.292372 / 0.469472 = 0.622767, arcsin = 38.51853 deg;
  // beta_p = (38.51853 + 17) / 2 = 27.75926 deg, beta_a = (38.51853 - 17) / 2 = 10.75926 deg;
  // J_p = 1.469472 / 0.530528 = 2.769826, J_a = 1 / J_p = 0.361033.
  const double phi = 28.0 * kDeg, phi_w = 17.0 * kDeg;
  CHECK_THAT(beta(StressState::passive, phi, phi_w) / kDeg, WithinRel(27.75926, 1e-6));
  CHECK_THAT(beta(StressState::active, phi, phi_w) / kDeg, WithinRel(10.75926, 1e-6));
  CHECK_THAT(J(StressState::passive, phi), WithinRel(2.769826, 1e-6));
  CHECK_THAT(J(StressState::active, phi), WithinRel(0.361033, 1e-5));
}

TEST_CASE("a wall as rough as the material takes the arcsin(1) limit", "[arc]") {
  const double phi = std::atan(0.53);
  CHECK_THAT(beta(StressState::passive, phi, phi),
             WithinRel(0.5 * (std::numbers::pi / 2 + phi), 1e-12));
  CHECK_THAT(beta(StressState::active, phi, phi),
             WithinRel(0.5 * (std::numbers::pi / 2 - phi), 1e-12));
}

TEST_CASE("a1 and a2 follow eqs 2 and 3", "[arc]") {
  // alpha = 45 deg, beta = 27.75926 deg: sin(72.75926) = 0.955068 so a1 = 1 / 0.955068 = 1.047046;
  // cos(72.75926) = 0.296387 so a2 = 1 - 1.047046 * 0.296387 = 0.689669.
  const double b = 27.75926 * kDeg;
  CHECK_THAT(a1(45.0 * kDeg, b), WithinRel(1.047046, 1e-5));
  CHECK_THAT(a2(45.0 * kDeg, b), WithinRel(0.689669, 1e-5));
}

TEST_CASE("closed form S(x) equals a numerical integration of eq 8", "[arc]") {
  const Material m = table1_material();
  const double alpha = 45.0 * kDeg;
  for (StressState state : {StressState::passive, StressState::active}) {
    const Coefficients c = coefficients(state, m, alpha);
    for (double S_top : {0.0, 1500.0}) {
      for (double x : {0.9, 0.6, 0.35, 0.2, 0.05}) {
        const double exact = closed_form_S(c, x, 1.0, S_top);
        const double numeric = integrate_eq8(state, m, alpha, 1.0, S_top, x, 20000);
        INFO(to_string(state) << " S_top " << S_top << " x " << x);
        CHECK_THAT(exact, WithinRel(numeric, 1e-6));
      }
    }
  }
}

TEST_CASE("closed form satisfies its own ODE x dS/dx = A1 S + A2 - A3 x", "[arc]") {
  const Coefficients c = coefficients(StressState::passive, table1_material(), 45.0 * kDeg);
  for (double x : {0.8, 0.4, 0.1}) {
    const double h = 1e-6;
    const double numeric =
        (closed_form_S(c, x + h, 1.0, 0.0) - closed_form_S(c, x - h, 1.0, 0.0)) / (2 * h);
    CHECK_THAT(dS_dx(c, x, closed_form_S(c, x, 1.0, 0.0)), WithinRel(numeric, 1e-6));
  }
}

TEST_CASE("closed form is continuous through its removable singularities A1 = 0 and A1 = 1",
          "[arc]") {
  Coefficients c{0, 0, 0, 0, 1.0, 300.0, 2000.0};
  const double at = closed_form_S(c, 0.5, 1.0, 10.0);
  c.A1 = 1.0 + 1e-7;
  CHECK_THAT(closed_form_S(c, 0.5, 1.0, 10.0), WithinRel(at, 1e-5));
  c.A1 = 0.0;
  const double at0 = closed_form_S(c, 0.5, 1.0, 10.0);
  c.A1 = 1e-7;
  CHECK_THAT(closed_form_S(c, 0.5, 1.0, 10.0), WithinRel(at0, 1e-5));
}

TEST_CASE("stacked sections carry S across their boundaries", "[arc]") {
  const Hopper h = hopper(1.0, {{0.3, 0.5}});
  const auto s = sections(h);
  REQUIRE(s.size() == 3);
  CHECK(s[0].state == StressState::passive);
  CHECK(s[1].state == StressState::active);
  CHECK(s[2].x_bottom == 0.0);
  // Integrating section by section with the oracle gives the same S below the vibrated part.
  const Material m = h.material;
  const double alpha = h.wedge.alpha;
  const double S_a = integrate_eq8(StressState::passive, m, alpha, 1.0, 0.0, 0.5, 20000);
  const double S_b = integrate_eq8(StressState::active, m, alpha, 0.5, S_a, 0.3, 20000);
  const double S_c = integrate_eq8(StressState::passive, m, alpha, 0.3, S_b, 0.2, 20000);
  CHECK_THAT(stress_at(h, 0.2), WithinRel(S_c, 1e-6));
  CHECK_THAT(stress_at(h, 0.5 - 1e-12), WithinRel(S_a, 1e-6));
}

TEST_CASE("active state throughout gives S rising down the hopper and no critical arch", "[arc]") {
  const Hopper h = hopper(1.0, {{0.0, 1.0}});
  double previous = stress_at(h, 1.0);
  for (double x = 0.95; x > 0.01; x -= 0.05) {
    const double S = stress_at(h, x);
    CHECK(S > previous);
    previous = S;
  }
  CHECK(critical_x(h) == 0.0);
}

TEST_CASE("passive state has a Walker-shaped profile that goes into tension", "[arc]") {
  const Hopper h = hopper(1.0);
  const double xc = critical_x(h);
  REQUIRE(xc > 0.0);
  CHECK(stress_at(h, xc * 1.01) > 0.0);
  CHECK(stress_at(h, xc * 0.99) < 0.0);
  CHECK(stress_at(h, 0.5) > stress_at(h, 0.95));  // rising from the top
}

TEST_CASE("calibrate_T puts the passive arch where asked", "[arc]") {
  Hopper h = hopper(1.0);
  h.material.T = calibrate_T(h, 0.25);
  CHECK_THAT(critical_x(h), WithinRel(0.25, 1e-9));
  CHECK_THAT(critical_outlet(h), WithinRel(0.5, 1e-9));  // 2 x tan 45
}

TEST_CASE("bad inputs are refused with the field named", "[arc][errors]") {
  Hopper h = hopper(1.0);
  h.material.phi_w = 30.0 * kDeg;  // rougher than the material
  CHECK_THROWS_WITH(critical_x(h),
                    Catch::Contains("phi_w") && Catch::Contains("must not exceed phi"));
  h = hopper(1.0);
  h.wedge.alpha = 90.0 * kDeg;
  CHECK_THROWS_WITH(critical_x(h), Catch::Contains("alpha") && Catch::Contains("(0, 90)"));
  h.wedge.alpha = 0.0;
  CHECK_THROWS_AS(critical_x(h), InvalidInput);
  h = hopper(1.0, {{0.8, 1.2}});
  CHECK_THROWS_WITH(critical_x(h),
                    Catch::Contains("vibrated[0]") && Catch::Contains("inside the hopper"));
  h = hopper(1.0, {{0.5, 0.4}});
  CHECK_THROWS_WITH(critical_x(h), Catch::Contains("vibrated[0]"));
  h = hopper(1.0, {{0.2, 0.4}, {0.3, 0.5}});
  CHECK_THROWS_WITH(critical_x(h), Catch::Contains("overlap"));
  h = hopper(1.0);
  h.material.T = std::nan("");
  CHECK_THROWS_WITH(critical_x(h), Catch::Contains("T"));
  h = hopper(-1.0);
  CHECK_THROWS_WITH(critical_x(h), Catch::Contains("H"));
}
