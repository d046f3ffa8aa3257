// bench stress: numerically hard scenes (dt past the limit, stiff cohesion, fast vibration,
// dense fills, fast drops, 3D) must each end with the status it states (ok without a diagnostic,
// unstable or escaped with one), every number finite.
#include <cmath>
#include <cstdio>
#include <sstream>

#include "lab/lab.hpp"
#include "lab/shared.hpp"

namespace hopperflow::bench {
namespace {

struct StressCase {
  std::string name, scene;
  std::vector<std::string> sets;
  dem::RunStatus expect = dem::RunStatus::ok;
  double dt_factor = 0.0;  // > 0: dt = factor x the stability limit (force_dt past 1)
  bool large{};            // --quick leaves it out (the two large cases: 90 % of the time)
};

int stress(const BenchOptions& o) {
  prepare_out(o);
  using enum dem::RunStatus;
  const std::vector<StressCase> cases{
      {"dt at the stability limit", "paper-2d", {"B=14", "h=3", "f=50"}, ok, 1.0},
      {"dt 1.5 x the stability limit", "paper-2d", {"B=14", "h=3", "f=50"}, escaped, 1.5},
      {"dt 3 x the stability limit", "paper-2d", {"B=14", "h=3", "f=50"}, unstable, 3.0},
      {"k_na ten times the paper's (2.5 N/m)", "paper-2d", {"k_na=2.5"}, ok},
      {"f = 500 Hz, A = 2 D (R_vib = 2.5 D)",
       "paper-2d",
       {"f=500", "A=2", "R_vib=2.5", "h=3"},
       unstable},
      {"deep fill: N = 3000",
       "paper-2d",
       {"N=3000", "t_open=0.1", "t_vib=0.15", "t_end=0.4"},
       ok,
       0.0,
       true},
      {"over-filled: N = 2000 under a 20 D wall", "paper-2d", {"N=2000", "wall_height=20", "h=3"}},
      {"dropped at 0.5 m/s", "paper-2d", {"fill_speed=0.5"}, ok},
      {"dropped at 2 m/s", "paper-2d", {"fill_speed=2"}, unstable},
      {"dropped at 10 m/s", "paper-2d", {"fill_speed=10"}, unstable},
      {"3D, N = 5000, W = 10 D", "paper-3d", {"N=5000", "W=10", "h=3"}, ok, 0.0, true},
  };
  std::ostringstream md;
  md << "## Stress suite (single thread"
     << (o.quick ? "; --quick: the two large cases left out" : "")
     << ")\n\n| case | expected | status | diagnostic | discharged | largest "
        "overlap | all finite | s |\n|---|---|---|---|---|---|---|---|\n";
  int bad = 0;
  for (const StressCase& c : cases) {
    if (o.quick && c.large) {
      md << "| " << c.name << " | " << dem::to_string(c.expect)
         << " | left out (--quick) | | | | | |\n";
      continue;
    }
    dem::Scene s = load(o, c.scene, c.sets);
    if (c.dt_factor > 0.0) {
      s.dt = c.dt_factor * dem::stable_time_step(s);
      s.force_dt = c.dt_factor > 1.0;
    }
    std::fprintf(stderr, "\rbench stress: %s ...                    ", c.name.c_str());
    const dem::RunResult r = run(s);
    bool finite = std::isfinite(r.discharged_fraction) && std::isfinite(r.max_overlap_ratio) &&
                  std::isfinite(r.kinetic_energy) && std::isfinite(r.fill_kinetic_energy);
    for (const auto& p : r.curve)
      finite = finite && std::isfinite(p.fraction) && std::isfinite(p.kinetic_energy);
    const bool as_stated = r.status == c.expect && r.diagnostic.empty() == (r.status == ok);
    if (!finite || !as_stated) ++bad;
    std::string note = r.diagnostic;
    if (!r.fill_complete)
      note += (note.empty() ? "" : "; ") + std::string("fill incomplete at t_open (") +
              std::to_string(r.N) + " of " + std::to_string(r.N_requested) + " in)";
    else if (!r.fill_settled)
      note += (note.empty() ? "" : "; ") + std::string("fill not settled at t_open");
    md << "| " << c.name << " | " << dem::to_string(c.expect) << " | " << (as_stated ? "" : "**")
       << dem::to_string(r.status) << (as_stated ? "" : "**") << " | " << note << " | "
       << num(r.discharged_fraction, 3) << " | " << num(100.0 * r.max_overlap_ratio, 1) << " % | "
       << (finite ? "yes" : "**no**") << " | " << num(r.wall_seconds, 1) << " |\n";
  }
  std::fprintf(stderr, "\n");
  md << "\n"
     << (bad == 0 ? "Every case ended with the status it states (a diagnostic where not ok), "
                    "all numbers finite.\n"
                  : std::to_string(bad) +
                        " case(s) ended otherwise than stated (in bold) or with non-finite "
                        "numbers.\n")
     << "\n";
  publish(o, "stress.md", md.str());
  return bad == 0 ? 0 : 1;
}

}  // namespace

int run_stress(const BenchOptions& o) {
  return stress(o);
}

}  // namespace hopperflow::bench
