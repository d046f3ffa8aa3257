// Wall motion and the hopper's walls.
#include <array>
#include <catch2/catch.hpp>
#include <cmath>
#include <numbers>

#include "dem/hopper.hpp"
#include "dem/system.hpp"

using namespace hopperflow::dem;

namespace {

// The paper's vibrator (R_vib = 1 D, A = 0.3 D, 70 Hz) starting at t = 0.1 s.
Vibrator paper_vibrator(bool flush_at_rest) {
  Vibrator v;
  v.R = 1e-4;
  v.A = 0.3e-4;
  v.f = 70.0;
  v.t_start = 0.1;
  v.flush_at_rest = flush_at_rest;
  return v;
}

// dr/dt against a central difference of r(t), at times across several periods.
void check_velocity_is_derivative(const Vibrator& v) {
  const double h = 1e-9;
  for (double t : {0.1003, 0.1071, 0.2345, 0.39}) {
    const double numeric = (radius(v, t + h) - radius(v, t - h)) / (2 * h);
    CHECK(radial_velocity(v, t) == Approx(numeric).epsilon(1e-5));
  }
}

}  // namespace

TEST_CASE("vibrator radial velocity is the derivative of its radius", "[dem][walls]") {
  const Vibrator v = paper_vibrator(false);
  CHECK(radius(v, 0.05) == v.R);
  CHECK(radial_velocity(v, 0.05) == 0.0);
  check_velocity_is_derivative(v);
  CHECK(radius(v, 0.1 + 0.25 / 70.0) == Approx(v.R + v.A));  // quarter period
}

TEST_CASE("vibrators sit R_vib - A outside the wall at height h and protrude A at rest",
          "[dem][walls]") {
  Scene s;
  s.B = 12e-4;
  s.h = 6e-4;
  const HopperGeometry g = hopper_geometry(s, 30e-4);
  REQUIRE(g.vibrators.size() == 2);
  for (const Vibrator& v : g.vibrators) {
    const SegmentWall& wall = v.centre.x() > 0 ? g.right : g.left;
    const Vec2 foot = closest_point(wall, v.centre);
    CHECK((foot - v.centre).norm() == Approx(s.R_vib - s.A));
    CHECK(foot.y() == Approx(s.h));
    CHECK(radius(v, 0.0) - (foot - v.centre).norm() == Approx(s.A));  // protrusion at rest
    CHECK_FALSE(inside_hopper(v, v.centre));                          // centre outside
  }
}

TEST_CASE("a vibrator flush at rest starts from its innermost point, continuously",
          "[dem][walls]") {
  Vibrator v = paper_vibrator(true);
  CHECK(radius(v, 0.05) == v.R - v.A);
  CHECK(radial_velocity(v, 0.05) == 0.0);
  CHECK(radius(v, 0.1) == Approx(v.R - v.A));  // no jump at the start
  CHECK(radial_velocity(v, 0.1) == Approx(0.0).margin(1e-12));
  const double period = 1.0 / 70.0;
  CHECK(radius(v, 0.1 + 0.25 * period) == Approx(v.R));  // crosses the mean outwards
  CHECK(radial_velocity(v, 0.1 + 0.25 * period) > 0.0);
  CHECK(radius(v, 0.1 + 0.5 * period) == Approx(v.R + v.A));  // outermost half a period in
  check_velocity_is_derivative(v);
  v.f = 0.0;  // unvibrated: flush throughout
  CHECK(radius(v, 0.3) == v.R - v.A);
}

TEST_CASE("the scene's vibrator_rest reaches the vibrators: flush touches the wall, no protrusion",
          "[dem][walls]") {
  Scene s;
  s.B = 12e-4;
  s.h = 6e-4;
  s.vibrator_rest = VibratorRest::flush;
  const HopperGeometry g = hopper_geometry(s, 30e-4);
  REQUIRE(g.vibrators.size() == 2);
  for (const Vibrator& v : g.vibrators) {
    CHECK(v.flush_at_rest);
    const SegmentWall& wall = v.centre.x() > 0 ? g.right : g.left;
    const Vec2 foot = closest_point(wall, v.centre);
    CHECK(radius(v, 0.0) - (foot - v.centre).norm() == Approx(0.0).margin(1e-15));
    // A particle resting on the wall at the vibrator's foot feels no vibrator at rest.
    const VibratorBody body(v, radius(v, 0.0));
    const Vec2 resting = foot + 0.5e-4 * v.inward;
    CHECK(body.distance(resting).distance >= 0.5e-4 * (1.0 - 1e-9));
  }
}

TEST_CASE("the gate holds the fill, then releases it at t_open", "[dem][walls]") {
  SystemSettings set = system_settings(Scene{});
  System<2> sys(set);
  sys.add_segment({Vec2(-5e-4, 0.0), Vec2(5e-4, 0.0)}, 0.02);
  for (int i = 0; i < 5; ++i)
    sys.add_particle(i, Vec<2>((i - 2) * 1.2e-4, 0.6e-4), 0.475e-4, 900.0, 0);
  double lowest = 1.0;
  while (sys.time < 0.02) {
    sys.step(1e-6);
    for (const auto& x : sys.particles().x) lowest = std::min(lowest, x.y());
  }
  CHECK(lowest > 0.4e-4);  // resting on the gate
  for (int k = 0; k < 10000; ++k) sys.step(1e-6);
  for (const auto& x : sys.particles().x) CHECK(x.y() < -0.3e-4);  // fell through after opening
}

namespace {

constexpr double kR = 0.475e-4;  // particle radius, m
constexpr double kD = 1e-4;      // D, m

SystemSettings weightless() {
  SystemSettings set = system_settings(Scene{});
  set.g = 0.0;
  set.particle_law.k_na = 0.0;
  return set;
}

// The force on one particle at q from the vibrators of `scene` at time t (first step from rest).
Vec2 vibrator_force(const Scene& scene, const Vec2& q, double t = 0.0) {
  System<2> sys(weightless());
  for (const Vibrator& v : vibrators_of(scene)) sys.add_vibrator(v);
  sys.time = t;
  sys.add_particle(0, Vec<2>(q.x(), q.y()), kR, 900.0, 0);
  sys.step(1e-7);
  return sys.particles().force[0];
}

Scene low_vibrators() {
  Scene s;
  s.B = 12e-4;
  s.h = 0.0;  // the circle reaches 1.35 D below the orifice level at rest, 1.65 D at full swing
  return s;
}

}  // namespace

TEST_CASE("a vibrator at h = 0 touches what is inside the hopper and nothing below the orifice",
          "[dem][walls]") {
  const Scene s = low_vibrators();
  const Vibrator v = vibrators_of(s)[1];  // the right one
  // Below the orifice level, deep inside the circle: untouched.
  for (const Vec2& q :
       {Vec2(0.5 * s.B + 0.2 * kD, -0.6 * kD), Vec2(0.5 * s.B - 0.1 * kD, -0.55 * kD),
        Vec2(0.5 * s.B + 0.6 * kD, -1.2 * kD)}) {
    REQUIRE((q - v.centre).norm() < v.R + v.A);
    CHECK(vibrator_force(s, q).norm() == 0.0);
    // At full swing too (a quarter period after the start).
    Scene moving = s;
    moving.t_vib = 0.0;
    CHECK(vibrator_force(moving, q, 0.25 / s.f).norm() == 0.0);
  }
  // Behind the wall, inside the circle: untouched.
  const Vec2 behind =
      v.wall_point + 0.3 * kD * Vec2(v.inward.y(), -v.inward.x()) - 0.6 * kD * v.inward;
  REQUIRE((behind - v.centre).norm() < v.R);
  CHECK(vibrator_force(s, behind).norm() == 0.0);
  // Beside the protruding cap, 0.05 D into it along the wall normal: pushed straight out with k_n
  // delta.
  const Vec2 apex = v.centre + v.R * v.inward;
  REQUIRE(apex.y() > 0.0);
  const Vec2 f = vibrator_force(s, apex + (kR - 0.05 * kD) * v.inward);
  CHECK(f.norm() == Approx(10.0 * 0.05 * kD).epsilon(1e-6));
  CHECK(f.normalized().dot(v.inward) == Approx(1.0).epsilon(1e-12));
}

TEST_CASE(
    "the vibrator's contact body is convex: circling its corner at a fixed distance, the force "
    "keeps its size",
    "[dem][walls]") {
  // The corner where the arc meets the orifice level: around it the nearest point moves from the
  // arc to the corner to the flat face, and the overlap stays what the distance says.
  const Scene s = low_vibrators();
  const Vibrator v = vibrators_of(s)[1];
  const double R = v.R;
  // The arc meets z = 0 on the hopper side at x = c_x - sqrt(R^2 - c_z^2).
  const Vec2 corner(v.centre.x() - std::sqrt(R * R - v.centre.y() * v.centre.y()), 0.0);
  REQUIRE(inside_hopper(v, corner));
  const Vec2 radial = (corner - v.centre).normalized();
  // From the arc's normal at the corner round the outside to the face's normal, straight down.
  const double from = std::atan2(radial.y(), radial.x()), to = 1.5 * std::numbers::pi;
  REQUIRE(from > 0.5 * std::numbers::pi);
  const double distance = kR - 0.05 * kD;
  double lowest = 1e9, highest = 0.0;
  for (int k = 0; k <= 40; ++k) {
    const double a = from + (to - from) * k / 40.0;
    const Vec2 f = vibrator_force(s, corner + distance * Vec2(std::cos(a), std::sin(a)));
    lowest = std::min(lowest, f.norm());
    highest = std::max(highest, f.norm());
  }
  CHECK(lowest == Approx(10.0 * 0.05 * kD).epsilon(1e-6));
  CHECK(highest == Approx(10.0 * 0.05 * kD).epsilon(1e-6));
}

namespace {

// The body of `v` at time t and the surface speed along the normal at q: analytic, from
// VibratorBody::surface_velocity, and numeric, -d(distance)/dt at the fixed point q.
struct SurfaceRate {
  BodyDistance at;
  Vec2 velocity;   // m/s
  double numeric;  // m/s
};
SurfaceRate surface_rate(const Vibrator& v, const Vec2& q, double t) {
  const double h = 1e-9;
  const VibratorBody body(v, radius(v, t));
  SurfaceRate s;
  s.at = body.distance(q);
  s.velocity = body.surface_velocity(s.at, radial_velocity(v, t));
  s.numeric = -(VibratorBody(v, radius(v, t + h)).distance(q).distance -
                VibratorBody(v, radius(v, t - h)).distance(q).distance) /
              (2 * h);
  return s;
}

}  // namespace

TEST_CASE(
    "a vibrator's surface moves along its normal at the rate its boundary moves there: the arc "
    "dilates, the flat faces and their corner stay, the arc's corners slide",
    "[dem][walls]") {
  // Every point within 0.6 D of the body, on a grid, at four phases of the swing: the velocity's
  // part along the contact normal is -d(distance)/dt (the overlap's true rate, which the dashpot
  // needs) and it has no part across it. A dilation field on the flat faces fails the first check
  // there (their line does not move), and at the corners it fails both.
  for (const double h : {0.0, 6e-4}) {
    Scene s = low_vibrators();
    s.h = h;
    s.t_vib = 0.0;
    const Vibrator v = vibrators_of(s)[1];
    std::array<int, 4> seen{};  // points nearest each feature
    for (const double phase : {0.1, 0.3, 0.6, 0.85}) {
      const double t = phase / s.f;
      const double rdot = radial_velocity(v, t);
      REQUIRE(std::abs(rdot) > 0.1 * 2.0 * std::numbers::pi * s.f * s.A);
      for (int a = 0; a <= 60; ++a)
        for (int b = 0; b <= 60; ++b) {
          const Vec2 q = v.centre + kD * Vec2(-2.0 + 4.0 * a / 60.0, -2.0 + 4.0 * b / 60.0);
          const SurfaceRate r = surface_rate(v, q, t);
          if (!(r.at.distance > 0.01 * kD && r.at.distance < 0.6 * kD)) continue;
          ++seen[static_cast<std::size_t>(r.at.feature)];
          INFO("h " << h << " t " << t << " q " << q.transpose() << " feature "
                    << static_cast<int>(r.at.feature));
          CHECK(r.velocity.dot(r.at.normal) == Approx(r.numeric).margin(1e-6 * std::abs(rdot)));
          CHECK(std::abs(r.velocity.x() * r.at.normal.y() - r.velocity.y() * r.at.normal.x()) <
                1e-12 * std::abs(rdot));
          if (r.at.feature == BodyDistance::Feature::face ||
              r.at.feature == BodyDistance::Feature::face_corner)
            CHECK(r.velocity.norm() == 0.0);
        }
    }
    // The grid reached the arc and its corners at both heights, the faces at h = 0.
    CHECK(seen[0] > 100);
    CHECK(seen[2] > 20);
    if (h == 0.0) {
      CHECK(seen[1] > 20);
      CHECK(seen[3] > 5);
    }
  }
}

TEST_CASE(
    "around the corner where a vibrator meets its wall the surface velocity turns continuously "
    "from the arc's dr/dt to the wall's rest",
    "[dem][walls]") {
  Scene s;
  s.B = 12e-4;
  s.h = 6e-4;
  s.t_vib = 0.0;
  const Vibrator v = vibrators_of(s)[1];
  const double t = 0.1 / s.f, rdot = radial_velocity(v, t), r = radius(v, t);
  REQUIRE(rdot > 0.0);
  // The upper corner: along the wall (tangent u, pointing up) from the foot of the centre.
  Vec2 u(v.inward.y(), -v.inward.x());
  if (u.y() < 0.0) u = -u;
  const Vec2 foot = v.centre + (s.R_vib - s.A) * v.inward;
  const double half = std::sqrt(r * r - (s.R_vib - s.A) * (s.R_vib - s.A));
  const Vec2 corner = foot + half * u;
  const Vec2 arc_normal = (corner - v.centre) / r, face_normal = -v.inward;
  const VibratorBody body(v, r);
  // From the arc's normal round the outside of the corner (through the wall's direction u) to the
  // face's normal; every point on the way is nearest the corner (required below).
  const double from = std::atan2(arc_normal.y(), arc_normal.x());
  double to = std::atan2(face_normal.y(), face_normal.x());
  while (to > from) to -= 2.0 * std::numbers::pi;
  Vec2 last = rdot * arc_normal;
  double largest_step = 0.0;
  for (int k = 0; k <= 400; ++k) {
    const double a = from + (to - from) * k / 400.0;
    const BodyDistance b = body.distance(corner + 0.3 * kD * Vec2(std::cos(a), std::sin(a)));
    REQUIRE((b.point - corner).norm() < 1e-12);
    const Vec2 w = body.surface_velocity(b, rdot);
    largest_step = std::max(largest_step, (w - last).norm());
    last = w;
  }
  CHECK(largest_step < 0.02 * rdot);
  CHECK(last.norm() < 1e-3 * rdot);  // at the wall's normal: at rest
  // Along the wall, above the corner: the corner's own speed r dr/dt / half-chord, faster than
  // the arc's dr/dt (a dilation field would give dr/dt half-chord / r there, slower).
  const BodyDistance mid = body.distance(corner + 0.3 * kD * u);
  REQUIRE(mid.feature == BodyDistance::Feature::arc_corner);
  const Vec2 slide = (r * rdot / half) * u;
  CHECK(slide.norm() > rdot);
  CHECK(body.surface_velocity(mid, rdot).dot(mid.normal) ==
        Approx(slide.dot(mid.normal)).epsilon(1e-12));
}

TEST_CASE(
    "a particle below the orifice face of a vibrator at h = 0 feels its spring and no dashpot "
    "while "
    "the vibrator grows",
    "[dem][walls]") {
  // The flat face on the orifice level does not move along its normal: a particle at rest against
  // it from below feels k_n delta, whatever the radius does.
  Scene s = low_vibrators();
  s.t_vib = 0.0;
  const Vibrator v = vibrators_of(s)[1];
  const double t = 0.1 / s.f;
  REQUIRE(radial_velocity(v, t) > 0.0);
  const VibratorBody body(v, radius(v, t));
  const Vec2 q(v.wall_point.x() - 0.15 * kD, -(kR - 0.05 * kD));
  REQUIRE(body.distance(q).feature == BodyDistance::Feature::face);
  const Vec2 f = vibrator_force(s, q, t);
  CHECK(f.x() == 0.0);
  CHECK(f.y() == Approx(-10.0 * 0.05 * kD).epsilon(1e-9));
}

TEST_CASE(
    "a particle resting on a vibrator that starts to grow is pushed out with the surface's speed",
    "[dem][walls]") {
  // The surface moves out at U = 2 pi f A when vibration starts; a particle at rest on it leaves
  // at (1 + e) U, e the particle-wall restitution (the surface barely slows during a contact).
  Scene s;
  s.B = 12e-4;
  s.h = 6e-4;
  s.f = 150.0;
  s.t_vib = 0.0;
  SystemSettings set = weightless();
  System<2> sys(set);
  for (const Vibrator& vib : vibrators_of(s)) sys.add_vibrator(vib);
  const Vibrator& v = sys.vibrators()[0];
  const Vec2 touching = v.centre + (v.R + kR) * v.inward;
  sys.add_particle(0, Vec<2>(touching.x(), touching.y()), kR, 900.0, 0);
  while (sys.time < 2e-4) sys.step(1e-6);
  const double U = 2.0 * std::numbers::pi * s.f * s.A;
  const double m = 900.0 * 4.0 / 3.0 * std::numbers::pi * kR * kR * kR;
  const double e = spring_dashpot(set.wall_law.k_n, set.wall_law.c_n, m).restitution;
  const Vec2 u = sys.particles().v[0];
  CHECK(u.norm() == Approx((1.0 + e) * U).epsilon(0.04));
  CHECK(u.normalized().dot(v.inward) == Approx(1.0).epsilon(1e-9));
}

TEST_CASE(
    "a System keeps its lists true to its state: particles added after steps, walls in any order",
    "[dem][system][invariants]") {
  SystemSettings set = system_settings(Scene{});
  set.particle_law.k_na = 0.0;
  System<2> sys(set);
  sys.add_segment({Vec2(-5e-4, 0.0), Vec2(5e-4, 0.0)});
  sys.add_particle(0, Vec<2>(0.0, 0.5e-4), 0.5e-4, 900.0, 0);
  for (int k = 0; k < 100; ++k) sys.step(1e-6);
  // A second particle just above the first after steps were taken: the next step must see it
  // (it reads the lists, which the addition marked stale) and push the two apart.
  sys.add_particle(1, Vec<2>(0.0, sys.particles().x[0].y() + 0.99e-4), 0.5e-4, 900.0, 1);
  sys.step(1e-6);
  REQUIRE(sys.pairs().size() == 1);
  CHECK(sys.particles().v[1].y() > 0.0);  // pushed up by the overlap, against gravity
  // A wall's history follows the wall, not its position among the kinds: a vibrator registered
  // before the segments and one registered after give the same run.
  const Scene scene;
  auto run = [&](bool vibrator_first) {
    System<2> s(set);
    const auto vibs = vibrators_of(scene);
    if (vibrator_first) s.add_vibrator(vibs[0]);
    s.add_segment({Vec2(-5e-4, 0.0), Vec2(5e-4, 0.0)});
    s.add_segment({Vec2(-5e-4, 0.0), Vec2(-5e-4, 1e-3)});
    if (!vibrator_first) s.add_vibrator(vibs[0]);
    // The first particle leans on the side wall, the rest lie on the floor.
    for (int i = 0; i < 4; ++i)
      s.add_particle(i, Vec<2>(-4.55e-4 + 1.1e-4 * i, 0.6e-4), 0.5e-4, 900.0, 0);
    for (int k = 0; k < 3000; ++k) s.step(1e-6);
    return s.particles().x;
  };
  const auto a = run(true), b = run(false);
  for (std::size_t i = 0; i < a.size(); ++i) CHECK((a[i] - b[i]).norm() < 1e-12);
}

TEST_CASE("a run's vibration measures: Gamma, the peak surface speed and the cycles run",
          "[dem][walls]") {
  Scene s;  // A = 0.3 D, f = 70 Hz, t_vib = 0.1 s
  const double w = 2.0 * std::numbers::pi * 70.0;
  const VibrationMeasures m = vibration_measures(s, 0.35);
  CHECK(m.gamma == Approx(0.3e-4 * w * w / 9.81));  // 0.59: the paper's working point
  CHECK(m.gamma == Approx(0.5917).epsilon(1e-3));
  CHECK(m.peak_speed == Approx(0.3e-4 * w));
  CHECK(m.cycles == Approx(70.0 * 0.25));
  CHECK(vibration_measures(s, 0.05).cycles == 0.0);  // stopped before the vibration started
  s.f = 0.0;
  const VibrationMeasures rest = vibration_measures(s, 0.4);
  CHECK(rest.gamma == 0.0);
  CHECK(rest.peak_speed == 0.0);
  CHECK(rest.cycles == 0.0);
}
