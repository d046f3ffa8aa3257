// The statistical f_crit (SPEC section 4) on synthetic cells whose P(total | f) is known: the
// interval covers the truth as often as it claims, the estimate is unbiased, the edge cases end
// as specified, and the adaptive search needs fewer runs than a plain grid for the same width.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <map>
#include <set>

#include "sweeps/statistical.hpp"
#include "sweeps/synthetic.hpp"

using namespace hopperflow::sweeps;

namespace {
// Runs a search to its end on a fixed answer rule.
template <class Total>
StatisticalResult run_rule(const StatisticalSettings& s, Total total, bool reverse_rounds = false,
                           std::vector<std::vector<RunRequest>>* rounds = nullptr) {
  StatisticalSearch search(s, 150.0, 5.0);
  for (std::vector<RunRequest> round = search.next(); !round.empty(); round = search.next()) {
    if (rounds) rounds->push_back(round);
    if (reverse_rounds) std::reverse(round.begin(), round.end());
    for (const RunRequest& r : round) search.add(r, total(r.f, r.replicate), false, 0.05);
  }
  return search.result();
}

void check_coverage(const CoverageStudy& c, double confidence) {
  INFO("coverage " << c.coverage << ", bias " << c.bias << " +- " << c.bias_se << " Hz, sd " << c.sd
                   << ", median runs " << c.median_runs << ", mean design effect "
                   << c.mean_design_effect);
  // 0.9 +- 0.04 over 500 cells is three binomial standard errors.
  CHECK(std::abs(c.coverage - confidence) <= 0.04);
  CHECK(std::abs(c.bias) <= 3.0 * c.bias_se);
}
}  // namespace

TEST_CASE(
    "the f_crit interval covers the true f_crit of synthetic cells as often as it claims, unbiased",
    "[sweeps][statistical][coverage]") {
  StatisticalSettings s;  // 8 replicates, level 0.5, 90 %, ci_width 20 Hz, 64 runs
  const CoverageStudy c = coverage_study(500, 0.0, s, 150.0, 5.0, 11);
  check_coverage(c, s.confidence);
  CHECK(c.mean_design_effect < 1.2);  // independent runs: hardly any correlation measured
}

TEST_CASE(
    "coverage holds when every replicate flows exactly above its own threshold (common packings)",
    "[sweeps][statistical][coverage]") {
  StatisticalSettings s;
  const CoverageStudy c = coverage_study(500, 1.0, s, 150.0, 5.0, 12);
  check_coverage(c, s.confidence);
  CHECK(c.mean_design_effect > 1.2);  // the shared packings are seen and paid for
}

TEST_CASE("shared packings probed at many frequencies do not make the interval overconfident",
          "[sweeps][statistical][coverage]") {
  // A narrow target width makes the search probe each of the 8 packings at up to 20 frequencies:
  // counted as independent runs they would give too narrow an interval (coverage about 0.73 with
  // the design effect switched off); divided by the design effect they must not.
  StatisticalSettings s;
  s.ci_width = 8.0;
  s.max_runs = 160;
  const CoverageStudy c = coverage_study(200, 1.0, s, 150.0, 5.0, 14);
  INFO("coverage " << c.coverage << ", mean design effect " << c.mean_design_effect);
  CHECK(c.coverage >= s.confidence - 3.0 * std::sqrt(s.confidence * (1.0 - s.confidence) / 200.0));
  CHECK(c.mean_design_effect > 1.5);
}

TEST_CASE("coverage holds at another level and confidence", "[sweeps][statistical][coverage]") {
  StatisticalSettings s;
  s.level = 0.75;
  s.confidence = 0.8;
  s.ci_width = 25.0;
  const CoverageStudy c = coverage_study(500, 0.0, s, 150.0, 5.0, 13);
  check_coverage(c, s.confidence);
}

TEST_CASE("a cell that always flows reports 0 with P(total | 0), one that never flows infinity",
          "[sweeps][statistical]") {
  const StatisticalSettings s;
  const StatisticalResult always = run_rule(s, [](double, int) { return true; });
  CHECK(always.kind == StatisticalResult::zero);
  CHECK(always.p_edge > 0.8);
  CHECK(always.p_edge_lo > s.level);
  CHECK(always.runs == 2 * s.replicates);  // settled by f = 0 and f_max
  CHECK_FALSE(always.non_monotonic);
  CHECK_THAT(always.text(150), Catch::StartsWith("0 (P "));
  const StatisticalResult never = run_rule(s, [](double, int) { return false; });
  CHECK(never.kind == StatisticalResult::infinite);
  CHECK(never.p_edge < 0.2);
  CHECK(never.p_edge_hi < s.level);
  CHECK(never.runs == 2 * s.replicates);
  CHECK_THAT(never.text(150), Catch::StartsWith("\u221e(150) (P "));
}

TEST_CASE("a sharp threshold is found inside its interval with the runs near it",
          "[sweeps][statistical]") {
  StatisticalSettings s;
  s.ci_width = 10.0;
  std::vector<std::vector<RunRequest>> rounds;
  const StatisticalResult r = run_rule(
      s, [](double f, int) { return f >= 62.0; }, false, &rounds);
  INFO(r.text(150));
  REQUIRE(r.kind == StatisticalResult::finite);
  CHECK(r.lo <= 62.0);
  CHECK(r.hi >= 60.0);  // the data can only say "between the last failing and first total probe"
  CHECK(std::min(r.hi, 150.0) - std::max(r.lo, 0.0) <= s.ci_width);
  CHECK_FALSE(r.non_monotonic);
  // After f = 0 and f_max, every round probes within the current bracket of the step.
  for (std::size_t k = 1; k < rounds.size(); ++k) {
    CHECK(rounds[k].size() == static_cast<std::size_t>(s.replicates));
    CHECK(rounds[k].front().f > 0.0);
    CHECK(rounds[k].front().f < 150.0);
  }
}

TEST_CASE("runs that flow at low f and stop at high f are flagged non-monotonic",
          "[sweeps][statistical]") {
  StatisticalSettings s;
  const StatisticalResult r = run_rule(s, [](double f, int) { return f < 75.0; });
  CHECK(r.non_monotonic);
  CHECK(r.monotonic_p < kMonotonicAlpha);
  CHECK_THAT(r.text(150), Catch::Contains("(non-monotonic)"));
}

TEST_CASE("the monotonicity test rejects a reversal beyond chance and accepts noise",
          "[sweeps][statistical]") {
  CHECK(monotonicity_p_value({{0, 8, 0}, {50, 8, 4}, {100, 8, 8}}) ==
        1.0);  // monotone: nothing to test
  CHECK(monotonicity_p_value({{0, 8, 1}, {50, 8, 0}, {100, 8, 8}}) > 0.2);   // one run of chance
  CHECK(monotonicity_p_value({{0, 8, 8}, {50, 8, 0}, {100, 8, 8}}) < 0.01);  // all at 0, none at 50
  CHECK(monotonicity_p_value({{0, 16, 12}, {150, 16, 2}}) < 0.01);
}

TEST_CASE("unstable runs are left out of the fit and counted", "[sweeps][statistical]") {
  StatisticalSettings s;
  StatisticalSearch search(s, 150.0, 5.0);
  int k = 0;
  for (const RunRequest& r : search.next()) search.add(r, r.f > 0, (k++ % 4) == 0);
  const StatisticalResult res = search.result();
  CHECK(res.unstable == 4);
  CHECK(res.runs == 12);
  CHECK_THAT(res.text(150), Catch::Contains("(4 unstable)"));
  // Every run unstable: nothing was measured, and the search does not spend its budget on it.
  StatisticalSearch none(s, 150.0, 5.0);
  for (const RunRequest& r : none.next()) none.add(r, true, true);
  CHECK(none.next().empty());
  const StatisticalResult nothing = none.result();
  CHECK(nothing.kind == StatisticalResult::no_data);
  CHECK(nothing.text(150) == "no data (16 unstable)");
}

TEST_CASE("the search is deterministic: the same answers in another order give the same requests",
          "[sweeps][statistical]") {
  StatisticalSettings s;
  auto rule = [](double f, int r) {
    return f >= 40.0 + 7.0 * r;
  };  // each packing its own threshold
  std::vector<std::vector<RunRequest>> a, b;
  const StatisticalResult ra = run_rule(s, rule, false, &a);
  const StatisticalResult rb = run_rule(s, rule, true, &b);
  CHECK(a == b);
  CHECK(ra.text(150) == rb.text(150));
  CHECK(ra.estimate == rb.estimate);
}

TEST_CASE("a probed frequency chosen again gets new seeds, a new one the common packings",
          "[sweeps][statistical]") {
  StatisticalSettings s;
  s.replicates = 4;
  s.ci_width = 1.0;  // never reached: the budget ends the search
  s.max_runs = 200;
  std::vector<std::vector<RunRequest>> rounds;
  const StatisticalResult r = run_rule(
      s, [](double f, int rep) { return f >= 60.0 + (rep % 2 ? 10 : -10); }, false, &rounds);
  CHECK(r.runs == 200);
  std::map<double, int> blocks;
  for (std::size_t k = 1; k < rounds.size(); ++k) {
    const int block = blocks[rounds[k].front().f]++;
    for (int i = 0; i < s.replicates; ++i)
      CHECK(rounds[k][static_cast<std::size_t>(i)].replicate == block * s.replicates + i);
  }
}

TEST_CASE(
    "the adaptive search needs fewer runs than a grid of frequencies x replicates for the same "
    "width",
    "[sweeps][statistical][design]") {
  StatisticalSettings s;
  const std::vector<DesignRow> rows = compare_designs(200, 0.0, s, 150.0, 5.0, 21);
  const DesignRow& adaptive = rows.front();
  REQUIRE(adaptive.design == "adaptive");
  const DesignRow* cheapest = nullptr;
  for (const DesignRow& r : rows)
    if (r.design != "adaptive" && r.reached >= adaptive.reached &&
        (!cheapest || r.runs_per_cell < cheapest->runs_per_cell))
      cheapest = &r;
  INFO("adaptive: " << adaptive.runs_per_cell << " runs, " << adaptive.reached << " reached");
  REQUIRE(cheapest != nullptr);
  INFO("cheapest grid as good: " << cheapest->design << ", " << cheapest->runs_per_cell << " runs");
  CHECK(adaptive.runs_per_cell < cheapest->runs_per_cell);
  CHECK(adaptive.reached >
        0.75);  // the flattest truths (s up to f_max / 2) cannot be resolved in 16 rounds
}

TEST_CASE("bad statistical settings are refused by the search", "[sweeps][statistical]") {
  StatisticalSettings s;
  s.max_runs = 2 * s.replicates - 1;
  CHECK_THROWS(StatisticalSearch(s, 150.0, 5.0));
  CHECK_THROWS(LogisticPosterior(150.0, 1.0));
  CHECK_THROWS(LogisticPosterior(150.0, 0.0));
}

TEST_CASE(
    "the lowest flowing frequency is flagged c when it empties much slower than those above it",
    "[sweeps][statistical]") {
  StatisticalSettings s;
  s.ci_width = 5.0;
  auto run = [&](double slow_delay) {
    StatisticalSearch search(s, 150.0, 5.0);
    std::set<double> flowing;
    for (std::vector<RunRequest> round = search.next(); !round.empty(); round = search.next())
      for (const RunRequest& r : round) {
        const bool total = r.f >= 40.0;
        if (total && r.f > 0.0) flowing.insert(r.f);
        search.add(r, total, false, r.f < 60.0 ? slow_delay : 0.05);
      }
    return std::make_pair(search.result(), flowing);
  };
  const auto [slow, flowing] = run(0.2);
  REQUIRE(flowing.size() > 1);
  REQUIRE(*flowing.begin() < 60.0);  // the search probed a slow flowing frequency
  REQUIRE(slow.slow_f.has_value());
  CHECK(*slow.slow_f == *flowing.begin());
  CHECK_THAT(slow.text(150), Catch::Contains(", c"));
  CHECK_FALSE(run(0.06).first.slow_f.has_value());  // 1.2 x the faster ones: not "significantly"
}

TEST_CASE("the Clopper-Pearson interval of P(total) has its textbook values and edges",
          "[sweeps][probability]") {
  // 5 of 10 at 95 %: [0.1871, 0.8129] (Clopper & Pearson 1934; e.g. Agresti & Coull 1998).
  const BinomialEstimate half = clopper_pearson(5, 10, 0.95);
  CHECK(half.p == 0.5);
  CHECK(half.lo == Approx(0.18709).margin(5e-5));
  CHECK(half.hi == Approx(0.81291).margin(5e-5));
  // 0 of 16 and 16 of 16 at 90 %: the one-sided bound (0.05)^(1/16) in closed form.
  const double edge = std::pow(0.05, 1.0 / 16.0);
  const BinomialEstimate none = clopper_pearson(0, 16, 0.9), all = clopper_pearson(16, 16, 0.9);
  CHECK(none.lo == 0.0);
  CHECK(none.hi == Approx(1.0 - edge).epsilon(1e-9));
  CHECK(all.hi == 1.0);
  CHECK(all.lo == Approx(edge).epsilon(1e-9));
  // Mirror symmetry, and a wider interval at a higher confidence.
  const BinomialEstimate three = clopper_pearson(3, 16, 0.9),
                         thirteen = clopper_pearson(13, 16, 0.9);
  CHECK(three.lo == Approx(1.0 - thirteen.hi).epsilon(1e-9));
  CHECK(three.hi == Approx(1.0 - thirteen.lo).epsilon(1e-9));
  const BinomialEstimate wide = clopper_pearson(3, 16, 0.99);
  CHECK(wide.lo < three.lo);
  CHECK(wide.hi > three.hi);
  CHECK(std::isnan(clopper_pearson(0, 0, 0.9).p));
}
