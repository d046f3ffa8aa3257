// Threads inside a step (Economies::threads, engine/dem/pair_kernel.hpp) change nothing: the
// same run to the bit on 1, 2 and 3 threads, because each particle still sums its pairs in
// pair-list order. And the pieces that make it so: the schedule of pairs among threads and the
// largest-overlap mark, which does not depend on the order the pairs are visited in.
#include <algorithm>
#include <catch2/catch.hpp>
#include <random>

#include "dem/hopper.hpp"
#include "dem/pair_kernel.hpp"
#include "dem/thread_balance.hpp"

using namespace hopperflow::dem;

namespace {

bool same_run(const RunResult& a, const RunResult& b) {
  if (a.curve.size() != b.curve.size() || a.discharged != b.discharged || a.steps != b.steps ||
      a.rebuilds != b.rebuilds)
    return false;
  for (std::size_t k = 0; k < a.curve.size(); ++k)
    if (a.curve[k].fraction != b.curve[k].fraction ||
        a.curve[k].kinetic_energy != b.curve[k].kinetic_energy)
      return false;
  return a.max_overlap_ratio == b.max_overlap_ratio && a.kinetic_energy == b.kinetic_energy &&
         a.t50 == b.t50;
}

RunResult run_on(const Scene& s, int threads) {
  Economies e;
  e.threads = threads;
  return run_scene(s, e);
}

// Pairs (i < j), sorted by (i, j), as the cell list gives them, over n particles.
std::vector<Pair<3>> random_pairs(std::size_t n, std::size_t count, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> pick(0, static_cast<int>(n) - 1);
  std::vector<std::pair<int, int>> ij;
  while (ij.size() < count) {
    int a = pick(rng), b = pick(rng);
    if (a == b) continue;
    if (a > b) std::swap(a, b);
    ij.emplace_back(a, b);
  }
  std::sort(ij.begin(), ij.end());
  ij.erase(std::unique(ij.begin(), ij.end()), ij.end());
  std::vector<Pair<3>> pairs;
  pairs.reserve(ij.size());
  for (const auto& [a, b] : ij) pairs.push_back({a, b, Vec<3>::Zero()});
  return pairs;
}

}  // namespace

TEST_CASE("threads inside a step give bitwise the same run: 2D and 3D, 1, 2 and 3 threads",
          "[dem][threads]") {
  Scene s;
  s.N = 150;
  s.B = 12e-4;
  s.h = 3e-4;
  s.k_na = 0.02;  // cohesive enough to hold a while, weak enough to discharge by t_end
  s.t_open = 0.04;
  s.t_vib = 0.05;
  s.t_end = 0.12;
  SECTION("2D") {}
  SECTION("3D") {
    s.dim = 3;
    s.N = 200;
    s.W = 4e-4;
  }
  const RunResult one = run_on(s, 1);
  REQUIRE(one.status == RunStatus::ok);
  REQUIRE(one.discharged > 0);  // removals and rebuilds during the flow are exercised
  CHECK(same_run(run_on(s, 2), one));
  CHECK(same_run(run_on(s, 3), one));
}

TEST_CASE("the pair schedule gives every particle and pair one thread, and finds the cross pairs",
          "[dem][threads]") {
  const std::size_t n = 300;
  const std::vector<Pair<3>> pairs = random_pairs(n, 900, 7);
  for (int threads : {1, 2, 3, 8}) {
    const PairSchedule s = schedule_pairs(pairs, n, threads);
    const std::size_t T = static_cast<std::size_t>(threads);
    REQUIRE(s.first_particle.size() == T + 1);
    REQUIRE(s.first_pair.size() == T + 1);
    CHECK(s.first_particle.front() == 0);
    CHECK(s.first_particle.back() == n);
    CHECK(s.first_pair.front() == 0);
    CHECK(s.first_pair.back() == pairs.size());
    std::vector<std::size_t> expected_cross;
    for (std::size_t t = 0; t < T; ++t) {
      CHECK(s.first_particle[t] <= s.first_particle[t + 1]);
      CHECK(s.first_pair[t] <= s.first_pair[t + 1]);
      for (std::size_t k = s.first_pair[t]; k < s.first_pair[t + 1]; ++k) {
        const std::size_t i = static_cast<std::size_t>(pairs[k].i);
        CHECK(i >= s.first_particle[t]);  // a pair belongs to the owner of its first particle
        CHECK(i < s.first_particle[t + 1]);
        if (static_cast<std::size_t>(pairs[k].j) >= s.first_particle[t + 1])
          expected_cross.push_back(k);
      }
      // About equal shares: within one particle's pairs of an equal split.
      CHECK(static_cast<double>(s.first_pair[t + 1] - s.first_pair[t]) <
            static_cast<double>(pairs.size()) / threads + 20.0);
    }
    CHECK(s.cross == expected_cross);
    CHECK((threads == 1) == s.cross.empty());
    // Each cross pair is listed once under its second particle, in pair order.
    std::vector<int> seen(s.cross.size(), 0);
    for (std::size_t q = 0; q < n; ++q)
      for (std::size_t m = s.first_incoming[q]; m < s.first_incoming[q + 1]; ++m) {
        CHECK(static_cast<std::size_t>(pairs[s.cross[s.incoming[m]]].j) == q);
        if (m > s.first_incoming[q]) CHECK(s.incoming[m] > s.incoming[m - 1]);
        ++seen[s.incoming[m]];
      }
    CHECK(std::all_of(seen.begin(), seen.end(), [](int c) { return c == 1; }));
  }
}

TEST_CASE("a weighted pair schedule gives each thread about the same weight", "[dem][threads]") {
  const std::size_t n = 300;
  const std::vector<Pair<3>> pairs = random_pairs(n, 900, 7);
  // The first third of the pairs costs ten times the rest: the first thread's share shrinks.
  auto weight = [&](std::size_t k) { return k < pairs.size() / 3 ? 10.0 : 1.0; };
  double total = 0.0;
  for (std::size_t k = 0; k < pairs.size(); ++k) total += weight(k);
  for (int threads : {2, 3}) {
    const PairSchedule even = schedule_pairs(pairs, n, threads);
    const PairSchedule s = schedule_pairs(pairs, n, threads, weight);
    CHECK(s.first_pair[1] < even.first_pair[1]);
    CHECK(s.first_pair.back() == pairs.size());
    CHECK(s.first_particle.back() == n);
    for (std::size_t t = 0; t < static_cast<std::size_t>(threads); ++t) {
      double w = 0.0;
      for (std::size_t k = s.first_pair[t]; k < s.first_pair[t + 1]; ++k) w += weight(k);
      // Within one particle's pairs (a few, at most ten each) of an equal share.
      CHECK(std::abs(w - total / threads) < 10.0 * 12);
      if (t > 0) CHECK(pairs[s.first_pair[t]].i != pairs[s.first_pair[t] - 1].i);
    }
  }
}

TEST_CASE("the largest-overlap mark is the same whatever order and chunks the pairs come in",
          "[dem][threads]") {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  struct Offer {
    double delta, r_min;
    std::size_t pair;
    int i;
  };
  std::vector<Offer> offers;
  for (std::size_t k = 0; k < 500; ++k)
    offers.push_back({1e-6 * u(rng), 4.5e-5 + 1e-6 * u(rng), k, static_cast<int>(k % 97)});
  offers[400] = offers[123];  // the same overlap ratio twice: the first pair keeps the mark
  offers[400].pair = 400;
  offers[123].delta = 2e-6;
  offers[400].delta = 2e-6;
  OverlapMark serial;
  for (const Offer& o : offers) serial.offer(o.delta, o.r_min, o.pair, o.i);
  REQUIRE(serial.pair == 123);
  CHECK(serial.ratio == 2e-6 / offers[123].r_min);
  for (unsigned seed = 0; seed < 5; ++seed) {
    std::vector<Offer> shuffled = offers;
    std::shuffle(shuffled.begin(), shuffled.end(), std::mt19937(seed));
    OverlapMark a, b, merged;
    for (std::size_t k = 0; k < shuffled.size(); ++k)
      (k < 200 ? a : b)
          .offer(shuffled[k].delta, shuffled[k].r_min, shuffled[k].pair, shuffled[k].i);
    merged.merge(b);
    merged.merge(a);
    CHECK(merged.ratio == serial.ratio);
    CHECK(merged.pair == serial.pair);
    CHECK(merged.index == serial.index);
  }
}

TEST_CASE("the threads' shares follow their measured speeds, half a step at a time",
          "[dem][threads]") {
  ThreadBalance b(2);
  CHECK(b.shares() == std::vector<double>{0.5, 0.5});
  b.record(0, 1.0, 200.0);  // thread 1 not measured yet: nothing changes
  CHECK(b.next_shares() == std::vector<double>{0.5, 0.5});
  b.record(1, 1.0, 100.0);  // thread 0 twice as fast (the measures add up until used)
  const std::vector<double> s = b.next_shares();
  CHECK(s[0] == Approx(0.5 * 0.5 + 0.5 * 2.0 / 3.0));
  CHECK(s[0] + s[1] == Approx(1.0));
  for (int k = 0; k < 30; ++k) {
    b.record(0, 1.0, 200.0);
    b.record(1, 1.0, 100.0);
    b.next_shares();
  }
  CHECK(b.shares()[0] == Approx(2.0 / 3.0));
  b.reset(3);
  CHECK(b.shares().size() == 3);
  CHECK(b.shares()[2] == Approx(1.0 / 3.0));
}
