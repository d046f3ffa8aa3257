// The collapse test of sweeps/collapse.hpp: isotonic fit, Kaplan-Meier, and whether the
// cross-validated score names the variable synthetic cells were drawn from.
#include <catch2/catch.hpp>
#include <cmath>
#include <numbers>
#include <random>

#include "sweeps/collapse.hpp"

using namespace hopperflow::sweeps;

TEST_CASE("the isotonic fit pools adjacent violators and shrinks each level",
          "[sweeps][collapse]") {
  // Outcomes 1, 0, 0, 1, 1 at x = 1..5: the first three pool to 1/3, shrunk to 1.5/4.
  const IsotonicFit fit =
      isotonic({{3.0, false}, {1.0, true}, {2.0, false}, {5.0, true}, {4.0, true}});
  REQUIRE(fit.x == std::vector<double>{1, 2, 3, 4, 5});
  CHECK(fit.p[0] == Approx(0.375));
  CHECK(fit.p[1] == Approx(0.375));
  CHECK(fit.p[2] == Approx(0.375));
  CHECK(fit.p[3] == Approx(0.75));
  CHECK(fit.at(3.5) == Approx(0.5625));  // halfway between the levels at 3 and 4
  CHECK(fit.at(-1.0) == Approx(0.375));  // beyond the data: the end values
  CHECK(fit.at(9.0) == Approx(0.75));
  // Ties are pooled before the fit: two runs at one x, one total.
  const IsotonicFit tied = isotonic({{1.0, true}, {1.0, false}, {2.0, true}});
  REQUIRE(tied.n == std::vector<int>{2, 1});
  CHECK(tied.p[0] == Approx(1.5 / 3.0));
}

TEST_CASE("Kaplan-Meier steps at each event, skips the censored, and finds its median",
          "[sweeps][collapse]") {
  // Events at 1, 2, 2 and 4; censored at 3 and 5.
  const SurvivalCurve c = kaplan_meier(
      {{1.0, true}, {2.0, true}, {2.0, true}, {3.0, false}, {4.0, true}, {5.0, false}});
  REQUIRE(c.t == std::vector<double>{1, 2, 4});
  CHECK(c.s[0] == Approx(5.0 / 6.0));
  CHECK(c.s[1] == Approx(0.5));
  CHECK(c.s[2] == Approx(0.25));  // two at risk after the censoring at 3
  REQUIRE(c.median.has_value());
  CHECK(*c.median == 2.0);
  CHECK(c.events == 4);
  // Greenwood on log(-log S) at t = 2: var = 1/(6 5) + 2/(5 3); the band holds S inside it.
  const double var = 1.0 / 30.0 + 2.0 / 15.0, half = 1.6448536 * std::sqrt(var) / std::log(2.0);
  CHECK(c.lo[1] == Approx(std::pow(0.5, std::exp(half))).epsilon(1e-5));
  CHECK(c.hi[1] == Approx(std::pow(0.5, std::exp(-half))).epsilon(1e-5));
  // Nothing happens: no median.
  CHECK_FALSE(kaplan_meier({{0.3, false}, {0.3, false}}).median.has_value());
}

namespace {

// The study's design (three amplitudes on their sqrt(2) grids, 16 seeds) with P(total) a jump
// from 0.1 to a plateau of 0.7 where `x` passes `onset`, each packing's onset shifted by a factor
// of its own (runs of one packing are dependent): shapes the isotonic fit was not built from.
std::vector<Trial> synthetic_study(const CollapseVariable& truth, double onset, std::mt19937& rng) {
  const double D = 1e-4;
  const std::vector<std::pair<double, std::vector<double>>> design{
      {0.15 * D, {20, 28.28, 40, 56.57, 80, 113.1, 160}},
      {0.3 * D, {14.14, 20, 28.28, 40, 56.57, 80, 113.1}},
      {0.6 * D, {7.071, 10, 14.14, 20, 28.28, 40, 56.57}}};
  std::normal_distribution<double> shift(0.0, 0.3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Trial> trials;
  for (const auto& [A, fs] : design)
    for (int seed = 0; seed < 16; ++seed) {
      const double own = onset + shift(rng);
      for (double f : fs) {
        Trial t{A, f, seed, false};
        t.total = u(rng) < (truth.of(t) > own ? 0.7 : 0.1);
        trials.push_back(t);
      }
    }
  return trials;
}

}  // namespace

TEST_CASE("the collapse score names the variable synthetic cells were drawn from",
          "[sweeps][collapse]") {
  // For each of the four readings as the truth, 20 synthetic studies: the true variable has the
  // lowest held-out loss in at least 16 (17-20 seen), and never loses to another by two standard
  // errors.
  const std::vector<CollapseVariable> vars = collapse_variables();
  const double D = 1e-4;
  std::mt19937 rng(20261224);
  for (std::size_t truth = 0; truth < vars.size(); ++truth) {
    // The onset at the middle of the design: A = 0.3 D at 40 Hz.
    const Trial middle{0.3 * D, 40.0, 0, false};
    const double onset = vars[truth].of(middle);
    int named = 0;
    for (int rep = 0; rep < 20; ++rep) {
      const std::vector<Trial> trials = synthetic_study(vars[truth], onset, rng);
      std::vector<CollapseScore> s;
      s.reserve(vars.size());
      for (const CollapseVariable& v : vars) s.push_back(cross_validated(trials, v));
      std::size_t best = 0;
      for (std::size_t k = 1; k < s.size(); ++k)
        if (s[k].delta < s[best].delta) best = k;
      named += best == truth ? 1 : 0;
      for (std::size_t k = 0; k < s.size(); ++k) {
        INFO("truth " << vars[truth].name << ", rep " << rep << ": " << vars[k].name << " delta "
                      << s[k].delta << " +- " << s[k].delta_se);
        CHECK(s[truth].delta <= s[k].delta + 2.0 * s[k].delta_se + 1e-12);
      }
    }
    WARN("truth " << vars[truth].name << ": named in " << named << " of 20");
    CHECK(named >= 16);
  }
}
