// The early stop of a run whose total discharge is ruled out (dem/early_stop.hpp): the fastest
// discharges read off curves, the rule, and a run stopped by it.
#include <catch2/catch.hpp>
#include <vector>

#include "dem/early_stop.hpp"
#include "dem/hopper.hpp"

using namespace hopperflow::dem;

namespace {
// A discharge at `rate` (fraction per s) from t0 until everything has left, sampled every 1 ms.
std::vector<CurvePoint> linear(double t0, double rate, double t_end) {
  std::vector<CurvePoint> c;
  for (int k = 0; k * 1e-3 <= t_end + 1e-12; ++k) {
    const double t = k * 1e-3;
    c.push_back({t, std::clamp((t - t0) * rate, 0.0, 1.0), 0.0});
  }
  return c;
}
}  // namespace

TEST_CASE("the fastest discharges are the shortest windows of any curve, level by level",
          "[dem][early_stop]") {
  FastestDischarge fastest;
  CHECK_FALSE(fastest.shortest_for(0.5));  // nothing seen: nothing ruled out
  fastest.add(linear(0.01, 10.0, 0.2));    // 0.1 per 10 ms
  CHECK(fastest.shortest(0) == Approx(1e-3));
  CHECK(fastest.shortest(9) == Approx(10e-3));   // 0.10
  CHECK(fastest.shortest(89) == Approx(90e-3));  // 0.90
  CHECK(fastest.shortest(99) == Approx(100e-3));
  fastest.add(linear(0.05, 20.0, 0.2));  // twice as fast: takes over every level
  CHECK(fastest.shortest(89) == Approx(45e-3));
  fastest.add(linear(0.0, 5.0, 0.2));  // slower: changes nothing
  CHECK(fastest.shortest(89) == Approx(45e-3));
  // A fraction between levels is bounded by the level below it.
  CHECK(*fastest.shortest_for(0.555) == Approx(fastest.shortest(54)));
  CHECK(*fastest.shortest_for(0.9) == Approx(fastest.shortest(89)));
  CHECK_FALSE(fastest.shortest_for(0.005));  // under one level: never ruled out
}

TEST_CASE("levels no run reached fall back to the highest one reached", "[dem][early_stop]") {
  FastestDischarge fastest;
  fastest.add(std::vector<CurvePoint>{{0.0, 0.0, 0.0}, {0.1, 0.3, 0.0}, {0.3, 0.3, 0.0}});
  CHECK(fastest.shortest(29) == Approx(0.1));
  CHECK(fastest.shortest(30) == std::numeric_limits<double>::infinity());
  CHECK(*fastest.shortest_for(0.9) == Approx(0.1));  // at least as long as 0.3 took
}

TEST_CASE("total is ruled out once even margin times the fastest flow would end after t_end",
          "[dem][early_stop]") {
  EarlyStop e;
  e.fastest.add(linear(0.0, 10.0, 0.2));  // 0.9 in 90 ms
  e.margin = 2.0;
  e.total = 0.9;
  // Nothing out: 0.9 needs 90 ms, at twice the speed 45 ms.
  CHECK_FALSE(total_ruled_out(e, 0.0, 0.40 - 0.046, 0.40));
  CHECK(total_ruled_out(e, 0.0, 0.40 - 0.044, 0.40));
  // Half out: 0.4 more needs 40 ms, 20 ms at twice the speed.
  CHECK_FALSE(total_ruled_out(e, 0.5, 0.40 - 0.021, 0.40));
  CHECK(total_ruled_out(e, 0.5, 0.40 - 0.019, 0.40));
  CHECK_FALSE(total_ruled_out(e, 0.9, 0.3999, 0.40));  // total already
  e.margin = 1.0;
  CHECK(total_ruled_out(e, 0.0, 0.40 - 0.089, 0.40));
}

TEST_CASE("a run whose total is ruled out stops there, flagged, on the path it would have taken",
          "[dem][early_stop][hopper]") {
  Scene s;
  s.N = 120;
  s.B = 5e-4;  // 5 D: arches, never total
  s.t_open = 0.04;
  s.t_vib = 0.05;
  s.t_end = 0.08;
  HopperRun<2> checkpoint(s);
  checkpoint.advance_to(s.t_vib);
  HopperRun<2> full = checkpoint, stopped = checkpoint;
  full.advance_to(s.t_end);
  const RunResult reference = full.result();
  REQUIRE(reference.discharged_fraction < 0.9);
  CHECK_FALSE(reference.stopped_early);
  EarlyStop e;
  e.fastest.add(linear(0.0, 90.0, 0.1));  // 0.9 in 10 ms: ruled out 5 ms before t_end
  stopped.set_early_stop(e);
  stopped.advance_to(s.t_end);
  const RunResult r = stopped.result();
  CHECK(r.stopped_early);
  CHECK(r.t_stop > s.t_end - 0.005);
  CHECK(r.t_stop <= s.t_end - 0.005 + s.count_interval + 1e-9);
  CHECK(r.steps < reference.steps);
  // The same run up to the stop, to the bit.
  REQUIRE(r.curve.size() >= 2);
  for (std::size_t k = 0; k + 1 < r.curve.size(); ++k) {
    CHECK(r.curve[k].t == reference.curve[k].t);
    CHECK(r.curve[k].kinetic_energy == reference.curve[k].kinetic_energy);
  }
  CHECK(r.status == RunStatus::ok);
}
