// Survival in time (sweeps/table.hpp): each run's time from t_vib to its first break, censored at
// its end when it never broke, and the Kaplan-Meier curve of those times per frequency.
#include <catch2/catch.hpp>

#include "sweeps/table.hpp"

using namespace hopperflow;
using namespace hopperflow::sweeps;

namespace {
StoredRun run(double f, std::optional<double> t10, double cycles,
              dem::RunStatus status = dem::RunStatus::ok) {
  StoredRun r;
  r.f = f, r.t10 = t10, r.cycles = cycles, r.status = status;
  return r;
}
}  // namespace

TEST_CASE("a run's first break is its t10 after t_vib, or censored where it ended",
          "[sweeps][survival]") {
  dem::Scene s;
  s.t_vib = 0.1, s.t_end = 0.4;
  auto check = [&](const StoredRun& r, double t, bool broke) {
    const auto [time, event] = first_break(r, s);
    CHECK(time == Approx(t));
    CHECK(event == broke);
  };
  check(run(50.0, 0.13, 0.0), 0.03, true);
  check(run(50.0, 0.05, 0.0), 0.0, true);  // broke before t_vib
  // Stopped early after 10 cycles at 50 Hz: censored at 0.2 s, not at t_end.
  check(run(50.0, std::nullopt, 10.0), 0.2, false);
  check(run(0.0, std::nullopt, 0.0), 0.3, false);  // unvibrated, no curve: t_end
  // An unvibrated run stopped early at 0.35 s: censored there (its curve's last point).
  StoredRun stopped = run(0.0, std::nullopt, 0.0);
  stopped.ended = 0.35;
  check(stopped, 0.25, false);
}

TEST_CASE("first-break curves are Kaplan-Meier per frequency, censored runs at risk until they end",
          "[sweeps][survival]") {
  dem::Scene s;
  s.t_vib = 0.0, s.t_end = 0.3;
  // At 40 Hz: breaks at 0.01 and 0.03 s; one run censored at 0.02 s (stopped early after 0.8
  // cycles), one at 0.3 s. Risk sets: 4 at 0.01 (S = 3/4), 2 at 0.03 (S = 3/4 x 1/2 = 3/8).
  const std::vector<StoredRun> runs{
      run(40.0, 0.01, 0.0), run(40.0, std::nullopt, 0.8),
      run(40.0, 0.03, 0.0), run(40.0, std::nullopt, 12.0),
      run(80.0, 0.02, 0.0), run(80.0, 0.01, 0.0, dem::RunStatus::unstable)};
  const auto curves = first_break_curves(runs, s, 0.9);
  REQUIRE(curves.size() == 2);
  const SurvivalCurve& c = curves.at(40.0);
  REQUIRE(c.t.size() == 2);
  CHECK(c.t[0] == Approx(0.01));
  CHECK(c.s[0] == Approx(0.75));
  CHECK(c.t[1] == Approx(0.03));
  CHECK(c.s[1] == Approx(0.375));
  CHECK(c.at_risk == 4);
  CHECK(c.events == 2);
  REQUIRE(c.median);
  CHECK(*c.median == Approx(0.03));
  for (std::size_t i = 0; i < c.s.size(); ++i) CHECK((c.lo[i] <= c.s[i] && c.s[i] <= c.hi[i]));
  // The unstable run does not count.
  CHECK(curves.at(80.0).at_risk == 1);
  CHECK(curves.at(80.0).s[0] == 0.0);
}
