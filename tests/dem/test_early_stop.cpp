// The early stop of a run whose total discharge is ruled out (dem/early_stop.hpp): the fastest
// discharges read off curves, the rule, and a run stopped by it.
#include <catch2/catch.hpp>
#include <random>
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
  fastest.add(linear(0.01, 10.0, 0.2));    // 0.1 per 10 ms, sampled every 1 ms
  // A rise seen between samples i and j may have taken only t[j-1] - t[i+1]: two samples less.
  CHECK(fastest.shortest(0) == 0.0);             // 0.01 within one sample interval
  CHECK(fastest.shortest(9) == Approx(8e-3));    // 0.10 seen over 10 ms
  CHECK(fastest.shortest(89) == Approx(88e-3));  // 0.90 seen over 90 ms
  CHECK(fastest.shortest(99) == Approx(98e-3));
  fastest.add(linear(0.05, 20.0, 0.2));  // twice as fast: takes over every level
  CHECK(fastest.shortest(89) == Approx(43e-3));
  fastest.add(linear(0.0, 5.0, 0.2));  // slower: changes nothing
  CHECK(fastest.shortest(89) == Approx(43e-3));
  // A fraction between levels is bounded by the level below it.
  CHECK(*fastest.shortest_for(0.555) == Approx(fastest.shortest(54)));
  CHECK(*fastest.shortest_for(0.9) == Approx(fastest.shortest(89)));
  CHECK_FALSE(fastest.shortest_for(0.005));  // under one level: never ruled out
}

TEST_CASE("levels no run reached fall back to the highest one reached", "[dem][early_stop]") {
  FastestDischarge fastest;
  fastest.add(std::vector<CurvePoint>{{0.0, 0.0, 0.0},
                                      {0.05, 0.0, 0.0},
                                      {0.1, 0.1, 0.0},
                                      {0.15, 0.2, 0.0},
                                      {0.2, 0.3, 0.0},
                                      {0.3, 0.3, 0.0}});
  CHECK(fastest.shortest(29) == Approx(0.05));  // 0.3 seen from 0.05 to 0.2 s: at least 0.05 s
  CHECK(fastest.shortest(30) == std::numeric_limits<double>::infinity());
  CHECK(*fastest.shortest_for(0.9) == Approx(0.05));  // at least as long as 0.3 took
}

TEST_CASE("total is ruled out once even margin times the fastest flow would end after t_end",
          "[dem][early_stop]") {
  EarlyStop e;
  e.fastest.add(linear(0.0, 10.0, 0.2));  // 0.9 seen in 90 ms: at least 88 ms
  e.margin = 2.0;
  e.total = 0.9;
  // Nothing out: 0.9 needs 88 ms, at twice the speed 44 ms.
  CHECK_FALSE(total_ruled_out(e, 0.0, 0.40 - 0.045, 0.40));
  CHECK(total_ruled_out(e, 0.0, 0.40 - 0.043, 0.40));
  // Half out: 0.4 more needs 38 ms, 19 ms at twice the speed.
  CHECK_FALSE(total_ruled_out(e, 0.5, 0.40 - 0.020, 0.40));
  CHECK(total_ruled_out(e, 0.5, 0.40 - 0.018, 0.40));
  CHECK_FALSE(total_ruled_out(e, 0.9, 0.3999, 0.40));  // total already
  e.margin = 1.0;
  CHECK(total_ruled_out(e, 0.0, 0.40 - 0.087, 0.40));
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
  e.fastest.add(linear(0.0, 90.0, 0.1));  // 0.9 in 8-10 ms: ruled out 4 ms before t_end
  stopped.set_early_stop(e);
  stopped.advance_to(s.t_end);
  const RunResult r = stopped.result();
  CHECK(r.stopped_early);
  CHECK(r.t_stop > s.t_end - 0.004);
  CHECK(r.t_stop <= s.t_end - 0.004 + s.count_interval + 1e-9);
  CHECK(r.steps < reference.steps);
  // The same run up to the stop, to the bit.
  REQUIRE(r.curve.size() >= 2);
  for (std::size_t k = 0; k + 1 < r.curve.size(); ++k) {
    CHECK(r.curve[k].t == reference.curve[k].t);
    CHECK(r.curve[k].kinetic_energy == reference.curve[k].kinetic_energy);
  }
  CHECK(r.status == RunStatus::ok);
}

namespace {
// A fraction that rises in bursts: `bursts` rises of random size, each over 0.05-3 ms at a random
// moment of [0, t_end], resolved every 0.01 ms (fine) and sampled every 1 ms (as stored).
struct Bursts {
  std::vector<double> t, fraction;  // fine
  std::vector<CurvePoint> sampled;
};

Bursts bursts(std::mt19937_64& rng, int count, double t_end) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  struct Burst {
    double start, length, size;
  };
  std::vector<Burst> b;
  double sum = 0.0;
  for (int k = 0; k < count; ++k) {
    b.push_back({u(rng) * t_end * 0.9, 5e-5 + u(rng) * 3e-3, u(rng)});
    sum += b.back().size;
  }
  Bursts out;
  for (int n = 0; n * 1e-5 <= t_end + 1e-12; ++n) {
    const double t = n * 1e-5;
    double f = 0.0;
    for (const Burst& x : b) f += x.size / sum * std::clamp((t - x.start) / x.length, 0.0, 1.0);
    out.t.push_back(t);
    out.fraction.push_back(f);
    if (n % 100 == 0) out.sampled.push_back({t, f, 0.0});
  }
  return out;
}
}  // namespace

TEST_CASE("a run that discharges as fast as one seen is never stopped, between samples or not",
          "[dem][early_stop]") {
  SECTION("a rise of 0.9 in 0.2 ms, seen between two samples 1 ms apart") {
    EarlyStop e;
    e.margin = 1.0;
    e.fastest.add(std::vector<CurvePoint>{{0.010, 0.0, 0.0}, {0.011, 0.9, 0.0}});
    // The same discharge from t = 0.4 ms before t_end would be total: not ruled out (a bound of
    // t[j] - t[i] = 1 ms would stop it).
    CHECK_FALSE(total_ruled_out(e, 0.0, 0.0996, 0.1));
  }
  SECTION("random bursts: every window of a fine curve that reaches total is kept") {
    std::mt19937_64 rng(12);
    int windows = 0;
    for (int trial = 0; trial < 40; ++trial) {
      const Bursts c = bursts(rng, 1 + trial % 6, 0.05);
      EarlyStop e;
      e.margin = 1.0;
      e.fastest.add(c.sampled);
      // A run that is at c's fraction at t_a and then flows exactly as c did becomes total at
      // the first t_b where c gained (total - fraction(t_a)); with t_end = t_b it must not stop.
      for (std::size_t a = 0; a < c.t.size(); a += 7) {
        const double needed = e.total - c.fraction[a];
        if (needed <= 0.0) break;
        std::size_t b = a;
        while (b < c.t.size() && c.fraction[b] - c.fraction[a] < needed) ++b;
        if (b == c.t.size()) break;
        ++windows;
        CHECK_FALSE(total_ruled_out(e, c.fraction[a], c.t[a], c.t[b]));
      }
    }
    CHECK(windows > 1000);
  }
}

TEST_CASE("a hopper run that becomes total just before t_end is not stopped by its own curve",
          "[dem][early_stop][hopper]") {
  Scene s;
  s.N = 120;
  s.B = 30e-4;  // wide enough to discharge
  s.t_open = 0.04;
  s.t_vib = 0.05;
  s.t_end = 0.4;
  HopperRun<2> checkpoint(s);
  checkpoint.advance_to(s.t_vib);
  HopperRun<2> full = checkpoint;
  full.advance_to(s.t_end);
  const RunResult reference = full.result();
  REQUIRE(reference.t90);
  // The same run with t_end just past its t90, stopped by the bound of its own curve at
  // margin 1: it must still discharge totally, at the same time.
  Scene tight = s;
  tight.t_end = *reference.t90 + 2e-4;
  HopperRun<2> again(tight);
  again.advance_to(tight.t_vib);
  EarlyStop e;
  e.margin = 1.0;
  e.fastest.add(reference.curve);
  again.set_early_stop(e);
  again.advance_to(tight.t_end);
  const RunResult r = again.result();
  CHECK_FALSE(r.stopped_early);
  REQUIRE(r.t90);
  CHECK(*r.t90 == *reference.t90);
}

TEST_CASE("with three classes a run stops only once its none/partial label is known too",
          "[dem][early_stop]") {
  EarlyStop e;
  e.fastest.add(linear(0.0, 10.0, 0.2));  // 0.9 seen in 90 ms, 0.05 in 5 ms: at least 3 ms
  e.margin = 2.0;
  e.none = 0.1;
  // 30 ms before t_end, 0.05 out: total is ruled out (needs 83 ms / 2) but partial is not
  // (0.05 more needs 3 ms / 2), so the run goes on; a partial run already stops.
  REQUIRE(total_ruled_out(e, 0.05, 0.37, 0.40));
  CHECK_FALSE(class_decided(e, 0.05, 0.37, 0.40));
  CHECK(class_decided(e, 0.15, 0.37, 0.40));
  CHECK(class_decided(e, 0.05, 0.40 - 0.0014, 0.40));  // partial ruled out: 2 x 1.4 < 3 ms
  e.none = 0.0;                                        // total or not only
  CHECK(class_decided(e, 0.05, 0.37, 0.40));
}
