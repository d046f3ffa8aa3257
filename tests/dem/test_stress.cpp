// Numerically hard scenes end in a clear status with finite numbers; the shortcuts that skip
// unneeded work leave the physics unchanged; a run stops once its class cannot change.
// (The long stress cases: `hopperflow bench stress`.)
#include <catch2/catch.hpp>
#include <cmath>

#include "dem/hopper.hpp"

using namespace hopperflow::dem;

namespace {
Scene small_scene() {
  Scene s;
  s.N = 100;
  s.B = 12e-4;
  s.h = 3e-4;
  s.t_open = 0.04;
  s.t_vib = 0.05;
  s.t_end = 0.09;
  return s;
}

bool same_run(const RunResult& a, const RunResult& b) {
  if (a.curve.size() != b.curve.size() || a.discharged != b.discharged) return false;
  for (std::size_t k = 0; k < a.curve.size(); ++k)
    if (a.curve[k].fraction != b.curve[k].fraction ||
        a.curve[k].kinetic_energy != b.curve[k].kinetic_energy)
      return false;
  return a.max_overlap_ratio == b.max_overlap_ratio;
}

// The status the case must end with: ok without a diagnostic, or unstable or escaped with one;
// every number finite.
void check_ends(const RunResult& r, RunStatus expected) {
  INFO(r.status << ": " << r.diagnostic);
  CHECK(r.status == expected);
  CHECK(r.diagnostic.empty() == (r.status == RunStatus::ok));
  CHECK((r.status == RunStatus::escaped) == (r.escaped > 0 && r.status != RunStatus::unstable));
  CHECK(std::isfinite(r.discharged_fraction));
  CHECK(std::isfinite(r.max_overlap_ratio));
  CHECK(std::isfinite(r.kinetic_energy));
  for (const CurvePoint& p : r.curve) {
    CHECK(std::isfinite(p.fraction));
    CHECK(std::isfinite(p.kinetic_energy));
  }
}
}  // namespace

TEST_CASE("skipping unneeded work changes nothing: each shortcut off gives bitwise the same run",
          "[dem][shortcuts]") {
  const Scene s = small_scene();
  const RunResult reference = run_scene(s);
  Economies every_step;
  every_step.rebuild_lists_on_half_skin_move = false;
  CHECK(same_run(run_scene(s, every_step), reference));
  Economies all_vibrator_candidates;
  all_vibrator_candidates.vibrator_contacts_within_reach = false;
  CHECK(same_run(run_scene(s, all_vibrator_candidates), reference));
  Scene dry = s;
  dry.k_na = 0.0;
  Economies cohesive_kernel;
  cohesive_kernel.cohesionless_kernel_when_dry = false;
  CHECK(same_run(run_scene(dry, cohesive_kernel), run_scene(dry)));
}

TEST_CASE("any neighbour skin gives bitwise the same run, in 2D and in 3D", "[dem][shortcuts]") {
  // The skin is a speed knob only (its default follows dim and N): the pair list is ordered by
  // (i, j) whatever the skin, and an entry beyond reach adds nothing.
  for (int dim : {2, 3}) {
    INFO(dim << "D");
    Scene s = small_scene();
    s.dim = dim;
    s.t_end = 0.07;
    const RunResult reference = run_scene(s);
    REQUIRE(reference.discharged > 0);
    for (double skin_D : {0.05, 0.4}) {
      INFO("skin " << skin_D << " D");
      s.skin = skin_D * s.d_max;
      const RunResult other = run_scene(s);
      CHECK(other.rebuilds != reference.rebuilds);  // the skin did change the lists
      CHECK(same_run(other, reference));
    }
  }
}

TEST_CASE("a run stops once the stop fraction has discharged, with the same t10, t50 and t90",
          "[dem][shortcuts]") {
  Scene s = small_scene();
  s.k_na = 0.0;  // cohesionless: discharges totally
  s.t_end = 0.3;
  const RunResult full = run_scene(s);
  REQUIRE(full.discharged_fraction == 1.0);
  s.stop_fraction = 0.9;
  const RunResult stopped = run_scene(s);
  CHECK(stopped.discharged_fraction >= 0.9);
  CHECK(stopped.discharged_fraction < 1.0);
  CHECK(stopped.steps < full.steps);
  CHECK(stopped.t10 == full.t10);
  CHECK(stopped.t50 == full.t50);
  CHECK(stopped.t90 == full.t90);
  // Without removal the discharged particles are counted where they fall: same class.
  s.stop_fraction = 1.0;
  Economies keep;
  keep.drop_discharged_particles = false;
  const RunResult kept = run_scene(s, keep);
  CHECK(kept.discharged_fraction == 1.0);
  CHECK(kept.t90.has_value());
}

TEST_CASE(
    "stress: stiff cohesion, fast vibration, fast drops and an over-filled hopper end as stated",
    "[dem][stress]") {
  SECTION("k_na ten times the paper's: ok") {
    Scene s = small_scene();
    s.k_na = 2.5;
    check_ends(run_scene(s), RunStatus::ok);
  }
  SECTION("f = 500 Hz with A = 2 D: unstable") {
    Scene s = small_scene();
    s.f = 500.0;
    s.A = 2e-4;
    s.R_vib = 2.5e-4;
    check_ends(run_scene(s), RunStatus::unstable);
  }
  SECTION("particles dropped at 10 m/s hit the walls too hard: unstable, with a diagnostic") {
    Scene s = small_scene();
    s.fill_speed = 10.0;
    const RunResult r = run_scene(s);
    check_ends(r, RunStatus::unstable);
    CHECK_THAT(r.diagnostic, Catch::Contains("overlap"));
  }
  SECTION("an over-filled hopper: the fill cannot all enter, and says so") {
    Scene s = small_scene();
    s.N = 1000;
    s.wall_height = 12e-4;
    const RunResult r = run_scene(s);
    check_ends(r, RunStatus::ok);
    CHECK_FALSE(r.fill_complete);
    CHECK_FALSE(r.fill_settled);
    CHECK(r.N < r.N_requested);
  }
  SECTION("dt at the stability limit runs ok; at twice it (forced) ends unstable") {
    Scene s = small_scene();
    s.dt = stable_time_step(s);
    check_ends(run_scene(s), RunStatus::ok);
    s.dt *= 2.0;
    s.force_dt = true;
    check_ends(run_scene(s), RunStatus::unstable);
  }
}
