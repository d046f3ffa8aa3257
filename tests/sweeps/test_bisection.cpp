// The f_crit search of SPEC section 4 on fake models with known answers.
#include <array>
#include <catch2/catch.hpp>
#include <cmath>

#include "sweeps/bisection.hpp"

using namespace hopperflow::sweeps;

namespace {
// A model that discharges totally where `flows(f)` holds, with t90 from `t90(f)`.
template <class Flows>
std::function<Probe(double)> model(Flows flows, int* calls, double t90_at = 0.2) {
  return [=](double f) {
    ++*calls;
    const bool total = flows(f);
    return Probe{f, total ? 1.0 : 0.0, total ? std::optional<double>(t90_at) : std::nullopt,
                 total ? FlowClass::total : FlowClass::none};
  };
}
}  // namespace

TEST_CASE("bisection brackets a monotone threshold to the tolerance", "[sweeps][bisection]") {
  for (double threshold : {3.0, 17.0, 63.0, 64.9, 149.0}) {
    for (double tol : {5.0, 10.0}) {
      int calls = 0;
      FcritSettings s;
      s.tolerance = tol;
      const FcritResult r =
          find_fcrit(s, 0.1, model([=](double f) { return f >= threshold; }, &calls));
      INFO("threshold " << threshold << " tolerance " << tol);
      REQUIRE(r.kind == FcritResult::bracket);
      CHECK(r.lo < threshold);
      CHECK(r.hi >= threshold);
      CHECK(r.hi - r.lo <= tol + 1e-9);
      CHECK_FALSE(r.non_monotonic);
      CHECK(calls == static_cast<int>(r.probes.size()));
      CHECK(calls <= max_probes(s));
    }
  }
}

TEST_CASE("bisection probes sit on the tolerance grid", "[sweeps][bisection]") {
  int calls = 0;
  FcritSettings s;
  const FcritResult r = find_fcrit(s, 0.1, model([](double f) { return f >= 63.0; }, &calls));
  for (const Probe& p : r.probes) CHECK(std::fmod(p.f, 5.0) == Approx(0.0).margin(1e-9));
  CHECK(r.lo == 60.0);
  CHECK(r.hi == 65.0);
  CHECK(r.text(150) == "60\u201365");
}

TEST_CASE("a cell that flows unvibrated has f_crit = 0 after one probe", "[sweeps][bisection]") {
  int calls = 0;
  const FcritResult r =
      find_fcrit(FcritSettings{}, 0.1, model([](double) { return true; }, &calls));
  CHECK(r.kind == FcritResult::zero);
  CHECK(calls == 1);
  CHECK(r.text(150) == "0");
}

TEST_CASE("a cell that never flows is infinity(f_max) after two probes", "[sweeps][bisection]") {
  int calls = 0;
  const FcritResult r =
      find_fcrit(FcritSettings{}, 0.1, model([](double) { return false; }, &calls));
  CHECK(r.kind == FcritResult::infinite);
  CHECK(calls == 2);
  CHECK(r.text(150) == "\u221e(150)");
}

TEST_CASE("a probe above the bracket that fails marks the cell non-monotonic",
          "[sweeps][bisection]") {
  int calls = 0;
  // Total from 50 Hz on, except at 55 Hz (B = 14 D in the paper is of this kind).
  const FcritResult r =
      find_fcrit(FcritSettings{}, 0.1, model([](double f) { return f >= 50 && f != 55; }, &calls));
  CHECK(r.kind == FcritResult::bracket);
  CHECK(r.lo == 45.0);
  CHECK(r.hi == 50.0);
  CHECK(r.non_monotonic);
  CHECK_THAT(r.text(150), Catch::Contains("non-monotonic"));
  // Without the check the same model looks monotone.
  FcritSettings no_check;
  no_check.check_above = false;
  CHECK_FALSE(find_fcrit(no_check, 0.1, model([](double f) { return f >= 50 && f != 55; }, &calls))
                  .non_monotonic);
}

TEST_CASE("a total but much slower discharge is flagged c", "[sweeps][bisection]") {
  FcritSettings s;
  auto slow_near = [](double f) {
    const bool total = f >= 63;
    const double t90 = f < 70 ? 0.1 + 0.25 : 0.1 + 0.1;  // 65 Hz: 2.5 times slower than 70+
    return Probe{f, total ? 1.0 : 0.0, total ? std::optional<double>(t90) : std::nullopt,
                 total ? FlowClass::total : FlowClass::none};
  };
  const FcritResult r = find_fcrit(s, 0.1, slow_near);
  REQUIRE(r.slow_f.has_value());
  CHECK(*r.slow_f == 65.0);
  CHECK(r.text(150) == "60\u201365, c65");
}

TEST_CASE("classification thresholds split none, partial and total", "[sweeps][bisection]") {
  const Thresholds t{0.1, 0.9};
  CHECK(classify(0.05, t) == FlowClass::none);
  CHECK(classify(0.10, t) == FlowClass::partial);
  CHECK(classify(0.89, t) == FlowClass::partial);
  CHECK(classify(0.90, t) == FlowClass::total);
}

namespace {
// A model with three classes: none below `partial_from`, partial up to `total_from`, total above.
std::function<Probe(double)> three_classes(double partial_from, double total_from, int* calls) {
  return [=](double f) {
    ++*calls;
    const FlowClass c = f >= total_from     ? FlowClass::total
                        : f >= partial_from ? FlowClass::partial
                                            : FlowClass::none;
    const double fraction = c == FlowClass::total ? 1.0 : (c == FlowClass::partial ? 0.5 : 0.0);
    return Probe{f, fraction, c == FlowClass::total ? std::optional<double>(0.2) : std::nullopt, c};
  };
}
}  // namespace

TEST_CASE("the bracket's lower end is a run with no significant discharge, not a partial one",
          "[sweeps][bisection]") {
  // Partial from 32 Hz, total from 63 Hz: the total edge is 60-65 and the run at 60 Hz is
  // partial, so the search bisects on below it to the last run of class none (30 Hz).
  const std::array<std::array<double, 4>, 4> cases{
      {{32, 63, 30, 65}, {61, 63, 60, 65}, {3, 63, 0, 65}, {1, 149, 0, 150}}};
  for (const auto& [partial_from, total_from, lo, hi] : cases) {
    int calls = 0;
    const FcritResult r =
        find_fcrit(FcritSettings{}, 0.1, three_classes(partial_from, total_from, &calls));
    INFO("partial from " << partial_from << ", total from " << total_from);
    REQUIRE(r.kind == FcritResult::bracket);
    CHECK(r.lo == lo);
    CHECK(r.hi == hi);
    const auto at = [&](double f) {
      for (const Probe& p : r.probes)
        if (p.f == f) return p.flow;
      FAIL("no probe at " << f);
      return FlowClass::partial;
    };
    CHECK(at(r.lo) == FlowClass::none);
    CHECK(at(r.hi) == FlowClass::total);
    CHECK_FALSE(r.partial_low);
    CHECK_FALSE(r.non_monotonic);
    CHECK(calls <= max_probes(FcritSettings{}));
  }
}

TEST_CASE("a cell that discharges partly unvibrated has no run of class none: said in the text",
          "[sweeps][bisection]") {
  int calls = 0;
  const FcritResult r = find_fcrit(FcritSettings{}, 0.1, three_classes(0, 63, &calls));
  REQUIRE(r.kind == FcritResult::bracket);
  CHECK(r.lo == 0.0);
  CHECK(r.hi == 65.0);
  CHECK(r.partial_low);
  CHECK(r.text(150) == "0\u201365 (partial at 0)");
}
