// The statistical method (SPEC section 4) on synthetic cells whose P(total | f) is known: the
// intervals of P0, P_max, f_on and f_crit cover the truth of generators of other shapes and
// dependences than the onset model's, the classes are stated only where decided, the edge cases
// end as specified, and the search probes the gaps an onset could hide in.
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

// The floor every interval must reach on every generator in the unit tests: 150 cells give a
// binomial standard error of 0.025 at 0.9; `hopperflow bench fcrit` measures on more cells
// (docs/statistics.md).
constexpr double kCoverageFloor = 0.8;

void check_generator(Generator g, std::uint64_t seed) {
  const StatisticalSettings s;
  const CoverageStudy c = coverage_study(g, 150, s, 150.0, 5.0, seed);
  auto show = [](const QuantityCoverage& q) {
    return std::to_string(q.covered) + "/" + std::to_string(q.cells) + " (at a bound " +
           std::to_string(q.at_bound_covered) + "/" + std::to_string(q.at_bound) + "), bias " +
           std::to_string(q.bias) + " +- " + std::to_string(q.bias_se);
  };
  INFO(to_string(g) << ": P0 " << show(c.p0) << "; P_max " << show(c.p_max) << "; f_on "
                    << show(c.f_on) << "; f_crit " << show(c.f_crit) << "; stated " << c.stated
                    << ", wrong " << c.wrong);
  for (const QuantityCoverage* q : {&c.p0, &c.p_max, &c.f_on, &c.f_crit}) {
    if (q->cells > 0) CHECK(q->coverage() >= kCoverageFloor);
    // Truths at a bound are few in some generators: the floor less three standard errors.
    if (q->at_bound > 0)
      CHECK(q->at_bound_covered >=
            kCoverageFloor * q->at_bound - 3.0 * std::sqrt(0.09 * q->at_bound));
  }
  // A stated class is wrong at most as often as the confidence allows (plus three SEs).
  CHECK(c.wrong <= 0.1 * c.stated + 3.0 * std::sqrt(0.09 * std::max(1, c.stated)));
}
}  // namespace

TEST_CASE("the intervals cover the truth of a logistic P rising from 0 to 1 (the old model)",
          "[sweeps][statistical][coverage]") {
  check_generator(Generator::logistic, 11);
}
TEST_CASE("the intervals cover the truth of a plateau below 1 with independent runs",
          "[sweeps][statistical][coverage]") {
  check_generator(Generator::plateau, 12);
}
TEST_CASE("the intervals cover the truth of a jump at onset with threshold-like packings",
          "[sweeps][statistical][coverage]") {
  check_generator(Generator::jump, 13);
}
TEST_CASE("the intervals cover the truth when packings are not monotone in f",
          "[sweeps][statistical][coverage]") {
  check_generator(Generator::wavy, 14);
}
TEST_CASE("the intervals cover the truth of packings with a random effect on the logit scale",
          "[sweeps][statistical][coverage]") {
  check_generator(Generator::random_effect, 15);
}
TEST_CASE("the intervals cover the truth where vibration does nothing",
          "[sweeps][statistical][coverage]") {
  check_generator(Generator::no_effect, 16);
}

TEST_CASE("a cell that always flows reports 0, one that never flows infinity, in two rounds",
          "[sweeps][statistical]") {
  const StatisticalSettings s;
  const StatisticalResult always = run_rule(s, [](double, int) { return true; });
  CHECK(always.kind == StatisticalResult::zero);
  CHECK(always.p0.median == 1.0);
  CHECK(always.p0.lo > s.level);
  CHECK(always.runs == 2 * s.replicates);  // no effect of vibration to locate
  CHECK_FALSE(always.non_monotonic);
  CHECK_THAT(always.text(150), Catch::StartsWith("0 (P0 1.00 ["));
  CHECK_THAT(always.onset_text(150), Catch::StartsWith("P0 1.00 ["));
  const StatisticalResult never = run_rule(s, [](double, int) { return false; });
  CHECK(never.kind == StatisticalResult::infinite);
  CHECK(never.p_max.hi < s.level);
  CHECK(never.runs <= 4 * s.replicates);  // rounds at f_max until "no effect" is decided
  CHECK_THAT(never.onset_text(150), Catch::Contains("no onset"));
  CHECK_THAT(never.text(150), Catch::StartsWith("\u221e(150) (P_max 0."));
}

TEST_CASE("a jump is located inside its interval, and no onset is left in an unprobed gap",
          "[sweeps][statistical]") {
  StatisticalSettings s;
  s.ci_width = 10.0;
  std::vector<std::vector<RunRequest>> rounds;
  const StatisticalResult r = run_rule(
      s, [](double f, int) { return f >= 62.0; }, false, &rounds);
  INFO(r.text(150) << "; " << r.onset_text(150));
  REQUIRE(r.kind == StatisticalResult::finite);
  CHECK(r.f_on.lo <= 62.0);
  CHECK(r.f_on.hi >= 60.0);  // the data can only say "between the last failing and first total"
  CHECK(r.f_on.hi - r.f_on.lo <= s.ci_width);
  CHECK_FALSE(r.onset_gap.has_value());
  CHECK(r.p_max.lo > 0.7);
  CHECK(r.p0.median == 0.0);
  // After f = 0 and f_max, every round probes inside (0, f_max), one block of replicates.
  for (std::size_t k = 1; k < rounds.size(); ++k) {
    CHECK(rounds[k].size() == static_cast<std::size_t>(s.replicates));
    CHECK(rounds[k].front().f > 0.0);
    CHECK(rounds[k].front().f < 150.0);
  }
}

TEST_CASE("an onset inside an unprobed gap is reported as the gap, with the probe that decides",
          "[sweeps][statistical]") {
  // B = 12 D, h = 6 D of the logistic Table 4: 0/8 at 0 Hz, then 7/16, 5/8, 6/8, 5/8, 7/8, 6/8
  // from 65 to 150 Hz, nothing between 0 and 65.
  std::vector<RunOutcome> runs;
  auto add = [&](double f, int n, int k) {
    for (int r = 0; r < n; ++r) runs.push_back({{f, r}, r < k, false, {}});
  };
  add(0, 8, 0), add(65, 16, 7), add(80, 8, 5), add(95, 8, 6), add(110, 8, 5), add(130, 8, 7);
  add(150, 8, 6);
  const StatisticalResult r = evaluate_runs(runs, StatisticalSettings{}, 150.0, 5.0);
  INFO(r.onset_text(150) << "; " << r.decide);
  REQUIRE(r.onset_gap.has_value());
  CHECK(r.onset_gap->first == 0.0);
  CHECK(r.onset_gap->second == 65.0);
  CHECK_THAT(r.onset_text(150), Catch::Contains("on 0\u201365 Hz (not probed)"));
  CHECK_THAT(r.decide, Catch::EndsWith("probe 0\u201365 Hz"));
  CHECK(r.p_max.lo < 42.0 / 64.0);  // 42 of the 64 vibrated runs emptied
  CHECK(r.p_max.hi > 42.0 / 64.0);
  CHECK(r.p_max.hi < 0.9);
}

TEST_CASE("a P(total | 0) at the level is undetermined, and says what would decide it",
          "[sweeps][statistical]") {
  std::vector<RunOutcome> runs;
  for (int r = 0; r < 8; ++r) {
    runs.push_back({{0.0, r}, r % 2 == 0, false, {}});  // 4 of 8: at the level
    runs.push_back({{150.0, r}, true, false, {}});
  }
  const StatisticalResult r = evaluate_runs(runs, StatisticalSettings{}, 150.0, 5.0);
  CHECK(r.kind == StatisticalResult::undetermined);
  CHECK_THAT(r.text(150), Catch::StartsWith("undetermined: "));
  CHECK_THAT(r.decide, Catch::Contains("at 0 Hz"));
  // 6 of 8 at 0 Hz: more seeds would tell, and the text says how many.
  for (int r = 0; r < 8; ++r) runs[static_cast<std::size_t>(2 * r)].total = r < 6;
  const StatisticalResult six = evaluate_runs(runs, StatisticalSettings{}, 150.0, 5.0);
  if (six.kind == StatisticalResult::undetermined)
    CHECK_THAT(six.decide, Catch::Matches("[0-9]+ more seeds at 0 Hz"));
}

TEST_CASE("runs that flow at a middle f and stop above it are flagged non-monotonic and misfit",
          "[sweeps][statistical]") {
  std::vector<RunOutcome> runs;
  for (const double f : {0.0, 50.0, 100.0, 150.0})
    for (int r = 0; r < 8; ++r) runs.push_back({{f, r}, f == 50.0, false, {}});
  const StatisticalResult r = evaluate_runs(runs, StatisticalSettings{}, 150.0, 5.0);
  CHECK(r.non_monotonic);
  CHECK(r.monotonic_p < kMonotonicAlpha);
  CHECK(r.misfit);
  CHECK(r.fit_p < kFitAlpha);
  CHECK_THAT(r.text(150), Catch::Contains("(non-monotonic)"));
  CHECK_THAT(r.text(150), Catch::Contains("(misfit, p "));
}

TEST_CASE("runs drawn from the fitted curve pass the goodness-of-fit test",
          "[sweeps][statistical]") {
  const StatisticalSettings s;
  hopperflow::dem::Random rng(5);
  int misfits = 0;
  for (int k = 0; k < 40; ++k) {
    SyntheticCell cell(Generator::plateau, rng, 150.0, s.level);
    misfits += run_adaptive(cell, s, 150.0, 5.0, rng).misfit ? 1 : 0;
  }
  CHECK(misfits <= 3);  // a 1 % test, 40 cells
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
  CHECK(ra.onset_text(150) == rb.onset_text(150));
}

TEST_CASE("a probed frequency chosen again gets new seeds, a new one the common packings",
          "[sweeps][statistical]") {
  StatisticalSettings s;
  s.replicates = 4;
  s.ci_width = 1.0;  // never reached: the budget ends the search
  s.max_runs = 120;
  std::vector<std::vector<RunRequest>> rounds;
  const StatisticalResult r = run_rule(
      s, [](double f, int rep) { return f >= 60.0 + (rep % 2 ? 10 : -10); }, false, &rounds);
  CHECK(r.runs == 120);
  std::map<double, int> blocks;
  blocks[0.0] = blocks[150.0] = 1;
  for (std::size_t k = 1; k < rounds.size(); ++k) {
    const int block = blocks[rounds[k].front().f]++;
    for (int i = 0; i < s.replicates; ++i)
      CHECK(rounds[k][static_cast<std::size_t>(i)].replicate == block * s.replicates + i);
  }
}

TEST_CASE("target P_max probes the plateau until its interval is narrow", "[sweeps][statistical]") {
  StatisticalSettings s;
  s.target = Target::p_max;
  s.p_width = 0.25;
  s.max_runs = 160;
  std::vector<std::vector<RunRequest>> rounds;
  const StatisticalResult r = run_rule(
      s, [](double f, int rep) { return f >= 30.0 && rep % 3 != 0; }, false, &rounds);
  INFO(r.runs << " runs; " << r.onset_text(150));
  CHECK(r.p_max.hi - r.p_max.lo <= s.p_width);
  CHECK(r.p_max.lo <= 2.0 / 3.0);
  CHECK(r.p_max.hi >= 2.0 / 3.0);
  for (std::size_t k = 1; k < rounds.size(); ++k) CHECK(rounds[k].front().f == 150.0);
}

TEST_CASE("bad statistical settings are refused by the search", "[sweeps][statistical]") {
  StatisticalSettings s;
  s.max_runs = 2 * s.replicates - 1;
  CHECK_THROWS(StatisticalSearch(s, 150.0, 5.0));
  CHECK_THROWS(OnsetModel(150.0, 1.0, 0.9));
  CHECK_THROWS(OnsetModel(150.0, 0.0, 0.9));
  CHECK_THROWS(OnsetModel(150.0, 0.5, 1.0));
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

TEST_CASE("the incomplete beta function has its closed forms", "[sweeps][probability]") {
  const double pi = std::acos(-1.0);
  for (const double x : {0.001, 0.05, 0.3, 0.5, 0.77, 0.999}) {
    INFO("x = " << x);
    // Beta(1/2, 1/2) is the arcsine law; Beta(1/2, 1) has F = sqrt(x); Beta(1, b) F = 1 - (1-x)^b.
    CHECK(incomplete_beta(0.5, 0.5, x) ==
          Approx(2.0 / pi * std::asin(std::sqrt(x))).epsilon(1e-10));
    CHECK(incomplete_beta(0.5, 1.0, x) == Approx(std::sqrt(x)).epsilon(1e-10));
    CHECK(incomplete_beta(1.0, 7.5, x) == Approx(1.0 - std::pow(1.0 - x, 7.5)).epsilon(1e-10));
    // Integer parameters: I_x(2, 3) = P(Binomial(4, x) >= 2).
    const double q = 1.0 - x;
    CHECK(incomplete_beta(2.0, 3.0, x) ==
          Approx(1.0 - std::pow(q, 4) - 4.0 * x * std::pow(q, 3)).epsilon(1e-10));
  }
  CHECK(incomplete_beta(3.0, 4.0, 0.0) == 0.0);
  CHECK(incomplete_beta(3.0, 4.0, 1.0) == 1.0);
}

TEST_CASE("the Jeffreys interval cuts the tails of Beta(k + 1/2, n - k + 1/2)",
          "[sweeps][probability]") {
  for (const auto& [k, n] : {std::pair{1, 8}, {3, 16}, {8, 8}, {0, 24}, {12, 24}}) {
    INFO(k << " of " << n);
    const BinomialEstimate e = jeffreys(k, n, 0.9);
    CHECK(e.p == Approx(static_cast<double>(k) / n));
    // Its ends at 0 when nothing emptied and at 1 when everything did, else the 5 % tails.
    if (k == 0)
      CHECK(e.lo == 0.0);
    else
      CHECK(incomplete_beta(k + 0.5, n - k + 0.5, e.lo) == Approx(0.05).margin(1e-9));
    if (k == n)
      CHECK(e.hi == 1.0);
    else
      CHECK(incomplete_beta(k + 0.5, n - k + 0.5, e.hi) == Approx(0.95).margin(1e-9));
    // Mirror symmetry.
    const BinomialEstimate m = jeffreys(n - k, n, 0.9);
    CHECK(e.lo == Approx(1.0 - m.hi).margin(1e-9));
  }
  // Narrower than the exact interval it is compared with (Brown, Cai & DasGupta 2001).
  const BinomialEstimate j = jeffreys(3, 16, 0.9), cp = clopper_pearson(3, 16, 0.9);
  CHECK(j.lo > cp.lo);
  CHECK(j.hi < cp.hi);
  CHECK(std::isnan(jeffreys(0, 0, 0.9).p));
}
