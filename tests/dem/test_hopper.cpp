// The hopper scene end to end, on small and short runs.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>

#include "dem/hopper.hpp"

using namespace hopperflow::dem;

namespace {
Scene small_scene() {
  Scene s;
  s.N = 120;
  s.B = 12e-4;
  s.t_open = 0.04;
  s.t_vib = 0.05;
  s.t_end = 0.08;
  return s;
}
}  // namespace

TEST_CASE("the same seed gives bitwise the same run, another seed another run",
          "[dem][hopper][determinism]") {
  const Scene s = small_scene();
  const RunResult a = run_scene(s), b = run_scene(s);
  REQUIRE(a.curve.size() == b.curve.size());
  for (std::size_t k = 0; k < a.curve.size(); ++k) {
    CHECK(a.curve[k].fraction == b.curve[k].fraction);
    CHECK(a.curve[k].kinetic_energy == b.curve[k].kinetic_energy);  // bitwise
  }
  CHECK(a.max_overlap_ratio == b.max_overlap_ratio);
  Scene other = s;
  other.seed = 2;
  const RunResult c = run_scene(other);
  bool differs = false;
  for (std::size_t k = 0; k < std::min(a.curve.size(), c.curve.size()); ++k)
    differs = differs || a.curve[k].kinetic_energy != c.curve[k].kinetic_energy;
  CHECK(differs);
}

TEST_CASE("fill enters in rows, settles on the gate, and cohesionless material discharges",
          "[dem][hopper]") {
  Scene s = small_scene();
  s.k_na = 0.0;
  s.t_end = 0.13;
  const RunResult r = run_scene(s);
  CHECK(r.status == RunStatus::ok);
  CHECK(r.N == 120);
  CHECK(r.fill_complete);
  CHECK(r.fill_settled);
  CHECK(r.discharged_fraction >= 0.9);
  REQUIRE(r.t50.has_value());
  CHECK(*r.t50 > s.t_open);
  CHECK(r.max_overlap_ratio < 0.1);
}

namespace {
// The fill of the paper scene (500 particles, B = 12 D) up to the gate's opening: the largest
// speed sampled every 50 us, the height of the first particle, and the state at t_open.
struct FillWatch {
  double max_speed = 0.0, first_z = 0.0;
  RunResult at_open;
  std::vector<Vec2> positions;
};
FillWatch watch_fill(FillPlacement placement, double fill_speed) {
  Scene s;
  s.B = 12e-4;
  s.fill_placement = placement;
  s.fill_speed = fill_speed;
  HopperRun<2> run(s);
  FillWatch w;
  for (double t = 5e-5; t < s.t_open - 1e-9; t += 5e-5) {
    run.advance_to(t);
    const auto& p = run.system().particles();
    if (w.first_z == 0.0 && p.size() > 0) w.first_z = p.x[0].y();
    w.max_speed = std::max(w.max_speed, run.system().max_speed());
  }
  run.advance_to(s.t_open + s.dt);  // the fill is judged at the gate's opening
  w.at_open = run.result();
  for (const auto& x : run.system().particles().x) w.positions.push_back(x);
  return w;
}
}  // namespace

TEST_CASE(
    "the heap placement fills gently: rows enter just above the heap, land slowly and settle "
    "inside the hopper",
    "[dem][hopper][fill]") {
  const FillWatch top = watch_fill(FillPlacement::top, 0.1);
  const FillWatch heap = watch_fill(FillPlacement::heap, 0.0);
  const double D = Scene{}.d_max;
  // The paper's rows enter at the top and fall about 25 D; heap rows start on the gate.
  CHECK(top.first_z > 20.0 * D);
  CHECK(heap.first_z < 1.0 * D);
  // m/s: rows landing from the top (about 0.28) against a loose lattice collapsing (about 0.11).
  CHECK(top.max_speed > 0.2);
  CHECK(heap.max_speed < 0.15);
  CHECK(heap.at_open.fill_complete);
  CHECK(heap.at_open.fill_settled);
  CHECK(heap.positions.size() == 500);
  const Scene s;
  for (const Vec2& x : heap.positions) {  // above the gate and inside the wedge's walls
    CHECK(x.y() > 0.0);
    CHECK(std::abs(x.x()) < 0.5 * 12e-4 + x.y() * std::tan(s.alpha));
  }
}

TEST_CASE("2D motion equals 3D motion restricted to one plane", "[dem][hopper][dimension]") {
  // A 3D slab whose particles all sit at the same depth moves exactly like the 2D system.
  SystemSettings set = system_settings(Scene{});
  System<2> flat(set);
  System<3> slab(set);
  const SegmentWall floor{Vec2(-1e-3, 0.0), Vec2(1e-3, 0.0)};
  const SegmentWall side{Vec2(-4e-4, 0.0), Vec2(-6e-4, 6e-4)};
  flat.add_segment(floor), flat.add_segment(side);
  slab.add_segment(floor), slab.add_segment(side);
  for (int i = 0; i < 30; ++i) {
    const int column = i % 6, row = i / 6;  // six particles a row
    const double x = -3e-4 + column * 1.05e-4, z = 0.6e-4 + row * 1.1e-4;
    const double r = 0.45e-4 + 0.05e-4 * ((i * 7) % 5) / 4.0;
    flat.add_particle(i, Vec<2>(x, z), r, 900.0, 0);
    slab.add_particle(i, Vec<3>(x, 2e-4, z), r, 900.0, 0);
  }
  for (int k = 0; k < 5000; ++k) {
    flat.step(1e-6);
    slab.step(1e-6);
  }
  for (std::size_t i = 0; i < flat.particles().size(); ++i) {
    CHECK(slab.particles().x[i].y() == 2e-4);  // never leaves the plane
    CHECK(slab.particles().x[i].x() == Approx(flat.particles().x[i].x()).margin(1e-12));
    CHECK(slab.particles().x[i].z() == Approx(flat.particles().x[i].y()).margin(1e-12));
    CHECK(slab.particles().omega[i].x() == 0.0);
    CHECK(slab.particles().omega[i].z() == 0.0);
    CHECK(slab.particles().omega[i].y() == Approx(flat.particles().omega[i]).margin(1e-6));
  }
}

TEST_CASE("an overlap past the bound stops the run as unstable with a diagnostic",
          "[dem][hopper][stability]") {
  Scene s = small_scene();
  s.k_n = 0.005;  // far too soft: impacts sink particles half a radius into each other
  s.k_na = 0.0;
  s.k_t = 0.001;
  s.overlap_limit = 0.1;
  const RunResult r = run_scene(s);
  CHECK(r.status == RunStatus::unstable);
  CHECK_THAT(r.diagnostic, Catch::Contains("overlap") && Catch::Contains("particle"));
  CHECK(r.t_stop < s.t_end);
  CHECK(std::isfinite(r.discharged_fraction));
}

TEST_CASE("a forced time step past the critical one ends unstable, never in NaN",
          "[dem][hopper][stability]") {
  Scene s = small_scene();
  s.dt = 1.2e-5;  // about 2.5 times the stability estimate
  s.force_dt = true;
  s.t_end = 0.05;
  const RunResult r = run_scene(s);
  CHECK(r.status == RunStatus::unstable);
  CHECK(std::isfinite(r.discharged_fraction));
  CHECK_FALSE(r.diagnostic.empty());
}

TEST_CASE("3D hopper with front and back walls runs and keeps particles inside the slab",
          "[dem][hopper][3d]") {
  Scene s = small_scene();
  s.dim = 3;
  s.N = 150;
  s.W = 3e-4;
  s.h = 2e-4;
  s.k_na = 0.0;
  s.t_end = 0.045;
  const RunResult r = run_scene(s);
  CHECK(r.status == RunStatus::ok);
  CHECK(r.N == 150);
  CHECK(r.fill_complete);
  CHECK(r.max_overlap_ratio < 0.1);
}

TEST_CASE("a run continued from the checkpoint at t_vib with another f equals a fresh run at f",
          "[dem][hopper][checkpoint]") {
  Scene s = small_scene();
  s.f = 0.0;
  HopperRun<2> checkpoint(s);
  checkpoint.advance_to(s.t_vib);
  for (double f : {40.0, 90.0}) {
    HopperRun<2> continued = checkpoint;
    continued.set_frequency(f);
    continued.advance_to(s.t_end);
    Scene fresh_scene = s;
    fresh_scene.f = f;
    const RunResult a = continued.result(), b = run_scene(fresh_scene);
    REQUIRE(a.curve.size() == b.curve.size());
    for (std::size_t k = 0; k < a.curve.size(); ++k)
      CHECK(a.curve[k].kinetic_energy == b.curve[k].kinetic_energy);  // bitwise
    CHECK(a.max_overlap_ratio == b.max_overlap_ratio);
    CHECK(a.discharged == b.discharged);
  }
}

TEST_CASE("an unstable run reports finite energies and fractions", "[dem][hopper][stability]") {
  Scene s = small_scene();
  s.dt = 1.2e-5;
  s.force_dt = true;
  s.t_end = 0.05;
  const RunResult r = run_scene(s);
  REQUIRE(r.status == RunStatus::unstable);
  CHECK(std::isfinite(r.kinetic_energy));
  for (const CurvePoint& c : r.curve) {
    CHECK(std::isfinite(c.kinetic_energy));
    CHECK(std::isfinite(c.fraction));
  }
}

TEST_CASE(
    "the protocol runs in seconds: the same fill at dt = 0.5 and 1 us inserts the same rows at the "
    "same times",
    "[dem][hopper][protocol]") {
  // The times (at the start of the step) at which the particle count grows during the fill.
  const Scene base = small_scene();
  auto insertions = [&](double dt) {
    Scene s = base;
    s.dt = dt;
    HopperRun<2> run(s);
    std::vector<std::pair<long, std::size_t>> grew;  // (time in ns, particles)
    while (run.time() < 8e-3) {
      const double t = run.time();
      const std::size_t before = run.system().particles().size();
      run.advance_to(t + dt);  // one step
      if (run.system().particles().size() != before)
        grew.emplace_back(std::lround(t * 1e9), run.system().particles().size());
    }
    return grew;
  };
  const auto coarse = insertions(1e-6), fine = insertions(0.5e-6);
  REQUIRE(coarse.size() >= 10);
  REQUIRE(fine.size() >= 10);
  // Every insertion is at a multiple of fill_interval, whatever dt.
  const long interval_ns = std::lround(base.fill_interval * 1e9);
  for (const auto& [t, n] : coarse) CHECK(t % interval_ns == 0);
  for (const auto& [t, n] : fine) CHECK(t % interval_ns == 0);
  // The first rows, before the settling heap makes the two runs differ, enter at the same times
  // with the same particles.
  const std::vector<std::pair<long, std::size_t>> first_coarse(coarse.begin(), coarse.begin() + 6),
      first_fine(fine.begin(), fine.begin() + 6);
  CHECK(first_coarse == first_fine);
}

TEST_CASE("t10, t50 and t90 are resolved to the count interval at any dt",
          "[dem][hopper][protocol]") {
  Scene s = small_scene();
  s.k_na = 0.0;
  s.t_end = 0.13;
  for (double dt : {1e-6, 0.7e-6}) {
    s.dt = dt;
    const RunResult r = run_scene(s);
    REQUIRE(r.t90.has_value());
    for (double t : {*r.t10, *r.t50, *r.t90}) {
      const double intervals = t / s.count_interval;
      CHECK(std::abs(intervals - std::round(intervals)) * s.count_interval <= 0.5 * dt + 1e-12);
    }
  }
}

TEST_CASE(
    "a particle behind a wall or out of the slab has escaped, one in the hopper or below the "
    "orifice has not",
    "[dem][hopper][escape]") {
  Scene s;
  s.B = 12e-4;
  const double wall = 20e-4, edge = 0.5 * s.B + 10e-4 * std::tan(s.alpha);  // the wall at z = 10 D
  CHECK_FALSE(escaped_hopper(s, wall, 0.0, 0.0, 10e-4));
  CHECK_FALSE(escaped_hopper(s, wall, edge - 0.1e-4, 0.0, 10e-4));
  CHECK(escaped_hopper(s, wall, edge + 0.1e-4, 0.0, 10e-4));
  CHECK(escaped_hopper(s, wall, -edge - 0.1e-4, 0.0, 10e-4));
  CHECK_FALSE(escaped_hopper(s, wall, 1e-2, 0.0, -1e-4));        // below the orifice: falling out
  CHECK_FALSE(escaped_hopper(s, wall, 1e-2, 0.0, wall + 1e-4));  // above the top: may fall back in
  Scene slab = s;
  slab.dim = 3;
  CHECK(escaped_hopper(slab, wall, 0.0, -1e-6, 10e-4));
  CHECK(escaped_hopper(slab, wall, 0.0, slab.W + 1e-6, 10e-4));
  CHECK_FALSE(escaped_hopper(slab, wall, 0.0, 0.5 * slab.W, 10e-4));
}

TEST_CASE(
    "particles flung over the top of an over-filled hopper are counted as escaped, never as "
    "discharged",
    "[dem][hopper][escape]") {
  // Filled to the top of a 10 D wall, with large vibrators high on the walls shaking at 150 Hz.
  Scene s;
  s.N = 400;
  s.B = 4e-4;
  s.wall_height = 10e-4;
  s.h = 6e-4;
  s.R_vib = 2e-4;
  s.A = 2e-4;
  s.f = 150.0;
  s.t_end = 0.2;
  for (const bool remove : {true, false}) {
    Economies e;
    e.drop_discharged_particles = remove;
    const RunResult r = run_scene(s, e);
    CHECK(r.status == RunStatus::escaped);
    CHECK(r.escaped > 0);
    CHECK_THAT(r.diagnostic, Catch::Contains("left the hopper other than through the orifice"));
    CHECK(r.discharged + r.escaped <= r.N);
    CHECK(r.discharged_fraction == Approx(static_cast<double>(r.discharged) / r.N));
  }
}

TEST_CASE(
    "golden run: positions after 20000 steps of a small vibrated cohesive scene match the stored "
    "reference",
    "[dem][hopper][golden]") {
  // 60 cohesive particles fill a B = 12 D hopper, the gate opens at 10 ms, the vibrators start at
  // 12 ms (h = 0, 150 Hz), and at 20 ms (20000 steps) every position is compared with
  // tests/data/golden/hopper-20000.txt to 1e-9 D. Any change to the physics changes these numbers:
  // a deliberate one regenerates the file with HOPPERFLOW_REGENERATE_GOLDEN=1 and says why.
  Scene s = small_scene();
  s.N = 60;
  s.h = 0.0;
  s.f = 150.0;
  s.t_open = 0.01;
  s.t_vib = 0.012;
  s.t_end = 0.02;
  HopperRun<2> run(s);
  run.advance_to(s.t_end);
  REQUIRE(run.system().time == Approx(0.02));
  const Particles<2>& p = run.system().particles();
  std::vector<std::pair<int, Vec<2>>> now;
  for (std::size_t i = 0; i < p.size(); ++i) now.emplace_back(p.id[i], p.x[i]);
  std::sort(now.begin(), now.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  const std::string path = std::string(HOPPERFLOW_TEST_DATA) + "/golden/hopper-20000.txt";
  if (std::getenv("HOPPERFLOW_REGENERATE_GOLDEN")) {
    std::ofstream out(path);
    out << "# id x_m z_m after 20000 steps (tests/dem/test_hopper.cpp, golden run)\n";
    char line[96];
    for (const auto& [id, x] : now) {
      std::snprintf(line, sizeof line, "%d %.17g %.17g\n", id, x.x(), x.y());
      out << line;
    }
  }
  std::ifstream in(path);
  REQUIRE(in.good());
  std::string header;
  std::getline(in, header);
  std::vector<std::pair<int, Vec<2>>> stored;
  int id;
  double x, z;
  while (in >> id >> x >> z) stored.emplace_back(id, Vec<2>(x, z));
  REQUIRE(stored.size() == now.size());
  REQUIRE(stored.size() >= 50);
  double worst = 0.0;
  for (std::size_t k = 0; k < now.size(); ++k) {
    CHECK(stored[k].first == now[k].first);
    worst = std::max(worst, (stored[k].second - now[k].second).norm());
  }
  CHECK(worst <= 1e-9 * s.d_max);
}
