// bench savings: each shortcut of the DEM off and on, side by side, with a check that it changes
// nothing (or, where it cannot be bitwise, not the flow class).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <sstream>

#include "common/files.hpp"
#include "lab/lab.hpp"
#include "lab/shared.hpp"

namespace hopperflow::bench {
namespace {

using nlohmann::json;

// Lifts a 2D state into the 3D system: y = 0, spin about y; the walls unchanged (segments and
// vibrators are infinite in y), no front and back walls.
dem::System<3> lifted(const dem::System<2>& s2) {
  dem::System<3> s3(s2.settings());
  const auto& p = s2.particles();
  dem::Particles<3> p3;
  for (std::size_t i = 0; i < p.size(); ++i) {
    p3.add(p.id[i], dem::Vec<3>(p.x[i].x(), 0.0, p.x[i].y()), p.radius[i], 1.0, p.colour[i]);
    p3.v.back() = dem::Vec<3>(p.v[i].x(), 0.0, p.v[i].y());
    p3.omega.back() = dem::Vec<3>(0.0, p.omega[i], 0.0);
    p3.inv_mass.back() = p.inv_mass[i];
    p3.inv_inertia.back() = p.inv_inertia[i];
  }
  s3.add_particles(p3);
  for (std::size_t k = 0; k < s2.segments().size(); ++k)
    s3.add_segment(s2.segments()[k], s2.segment_until(k));
  for (const dem::Vibrator& v : s2.vibrators()) s3.add_vibrator(v);
  s3.time = s2.time;
  return s3;
}

// The same 2D state in a fresh 2D system (no contact history), to compare like with like.
dem::System<2> copied(const dem::System<2>& s2) {
  return s2.fresh_copy(s2.settings());
}

template <int Dim>
double time_steps(dem::System<Dim>& s, long steps, double dt) {
  const auto start = Clock::now();
  for (long k = 0; k < steps; ++k) s.step(dt);
  return std::chrono::duration<double>(Clock::now() - start).count();
}

struct Saving {
  std::string what, scene, check;
  std::vector<double> before, after;  // s
};

void progress(const Saving& sv, int k, const BenchOptions& o) {
  std::fprintf(stderr, "\rbench savings: %s (%d/%d)          ", sv.what.c_str(), k + 1, o.repeat);
}

// One shortcut timed without (`before`) and with it (`after`), o.repeat pairs. expect_same: the
// shortcut must give bitwise the same run; otherwise (removal reorders the force sums, an early
// stop shortens the run) the class and t90 are compared.
Saving measured(const BenchOptions& o, Saving sv, const Setup& before, const Setup& after,
                bool expect_same) {
  dem::RunResult a, b;
  for (int k = 0; k < o.repeat; ++k) {  // alternate the order, so drift in speed is shared
    if (k % 2 == 0) {
      a = run(before), b = run(after);
    } else {
      b = run(after), a = run(before);
    }
    sv.before.push_back(a.wall_seconds);
    sv.after.push_back(b.wall_seconds);
    progress(sv, k, o);
  }
  auto t90 = [](const dem::RunResult& r) {
    return r.t90 ? num(*r.t90, 3) + " s" : std::string("none");
  };
  if (expect_same)
    sv.check = same_curve(a, b) ? "same run, bitwise" : "**runs differ**";
  else if (flow_class(a) != flow_class(b))
    sv.check = "**class differs**: " + flow_class(a) + " / " + flow_class(b);
  else
    sv.check = "same class; t90 " + t90(a) + (a.t90 == b.t90 ? " in both" : " / " + t90(b));
  return sv;
}

// The shortcuts that are a switch of the economies or of the scene, each measured on whole runs.
void switched_savings(const BenchOptions& o, std::vector<Saving>& rows) {
  const std::vector<std::string> vibrated{"B=14", "h=3", "f=50"};
  {
    dem::Scene s = load(o, "paper-2d", vibrated);
    s.stop_fraction = 1.0;
    dem::Economies off;
    off.drop_discharged_particles = false;
    rows.push_back(
        measured(o, {"discharged particles removed", "2D B=14 h=3 f=50, to empty", "", {}, {}},
                 {s, off}, s, false));
  }
  {
    dem::Scene s = load(o, "paper-2d", vibrated);
    dem::Scene full = s, stop = s;
    full.stop_fraction = 1.0;
    stop.stop_fraction = 0.9;
    rows.push_back(measured(o,
                            {"stop once the class is total (0.9)", "2D B=14 h=3 f=50", "", {}, {}},
                            full, stop, false));
  }
  {
    dem::Scene s = load(o, "paper-2d", {"B=12", "k_na=0", "f=0"});
    dem::Economies off;
    off.cohesionless_kernel_when_dry = false;
    rows.push_back(measured(o, {"no cohesion work when k_na = 0", "2D B=12 k_na=0 f=0", "", {}, {}},
                            {s, off}, s, true));
  }
  {
    dem::Scene s = load(o, "paper-2d", vibrated);
    dem::Economies off;
    off.vibrator_contacts_within_reach = false;
    rows.push_back(measured(o,
                            {"vibrator contacts only within reach", "2D B=14 h=3 f=50", "", {}, {}},
                            {s, off}, s, true));
  }
  {
    dem::Scene s = load(o, "paper-2d", vibrated);
    s.t_end = s.t_vib + 0.05;
    dem::Economies off;
    off.rebuild_lists_on_half_skin_move = false;
    rows.push_back(measured(
        o,
        {"neighbour lists rebuilt only when needed", "2D B=14 h=3 f=50, to t = 0.15 s", "", {}, {}},
        {s, off}, s, true));
  }
}

// The cell's settled state shared between the frequencies of a bisection: every frequency run
// from scratch against each continued from one copy of the state at the start of vibration.
Saving shared_settled_state(const BenchOptions& o) {
  const dem::Scene s = load(o, "paper-2d", {"B=12", "h=3"});
  const std::vector<double> fs{0.0, 80.0, 120.0, 140.0, 150.0};
  Saving sv{"settled state shared between a cell's frequencies",
            "2D B=12 h=3, f = 0, 80, 120, 140, 150 Hz",
            "",
            {},
            {}};
  bool same = true;
  for (int k = 0; k < o.repeat; ++k) {
    std::vector<dem::RunResult> fresh, shared;
    const auto t0 = Clock::now();
    for (double f : fs) {
      dem::Scene x = s;
      x.f = f;
      fresh.push_back(run(x));
    }
    const auto t1 = Clock::now();
    dem::Scene c = s;
    c.f = 0.0;
    dem::HopperRun<2> checkpoint(c);
    checkpoint.advance_to(c.t_vib);
    for (double f : fs) {
      dem::HopperRun<2> r = checkpoint;
      r.set_frequency(f);
      r.advance_to(s.t_end);
      shared.push_back(r.result());
    }
    const auto t2 = Clock::now();
    sv.before.push_back(std::chrono::duration<double>(t1 - t0).count());
    sv.after.push_back(std::chrono::duration<double>(t2 - t1).count());
    for (std::size_t i = 0; i < fs.size(); ++i) same = same && same_curve(fresh[i], shared[i]);
    progress(sv, k, o);
  }
  sv.check = same ? "every probe bitwise the same" : "**probes differ**";
  return sv;
}

// The 2D kernel against the 3D kernel on the same 2D state (the settled fill, lifted into 3D).
Saving kernel_2d(const BenchOptions& o) {
  const dem::Scene s = load(o, "paper-2d", {"B=14", "h=3", "f=50"});
  dem::HopperRun<2> r(s);
  r.advance_to(s.t_open);
  const long steps = o.quick ? 2000 : 20000;
  Saving sv{"2D kernel (no 3D work)",
            "2D B=14 h=3, " + std::to_string(steps) + " steps from the settled fill",
            "",
            {},
            {}};
  double worst = 0.0;
  for (int k = 0; k < o.repeat; ++k) {
    dem::System<2> a = copied(r.system());
    dem::System<3> b = lifted(r.system());
    sv.after.push_back(time_steps(a, steps, s.dt));
    sv.before.push_back(time_steps(b, steps, s.dt));
    for (std::size_t i = 0; i < a.particles().size(); ++i) {
      const dem::Vec<3>& x3 = b.particles().x[i];
      worst = std::max({worst, std::abs(a.particles().x[i].x() - x3.x()),
                        std::abs(a.particles().x[i].y() - x3.z()), std::abs(x3.y())});
    }
    progress(sv, k, o);
  }
  sv.check = "largest position difference 2D vs 3D: " + num(worst / s.d_max * 1e6, 3) + " µD";
  return sv;
}

// The table (stdout and savings.md) and, with --out, the raw times (savings.json).
void write_savings(const BenchOptions& o, const std::vector<Saving>& rows) {
  std::ostringstream md;
  md << "## Savings (single thread, median of " << o.repeat
     << " side-by-side pairs, order alternated)\n\n";
  md << "| shortcut | scene | without, s | with, s | saved | check |\n|---|---|---|---|---|---|\n";
  json raw = json::array();
  for (const Saving& sv : rows) {
    const double b = median(sv.before), a = median(sv.after);
    md << "| " << sv.what << " | " << sv.scene << " | " << num(b, 2) << " | " << num(a, 2) << " | "
       << num(100.0 * (b - a) / b, 0) << " % (×" << num(b / a, 2) << ") | " << sv.check << " |\n";
    raw.push_back({{"what", sv.what},
                   {"scene", sv.scene},
                   {"before", sv.before},
                   {"after", sv.after},
                   {"check", sv.check}});
  }
  md << "\n";
  publish(o, "savings.md", md.str());
  if (!o.out.empty()) write_file(out_path(o, "savings.json"), raw.dump(1) + "\n");
}

int savings(const BenchOptions& o) {
  prepare_out(o);
  std::vector<Saving> rows;
  switched_savings(o, rows);
  rows.push_back(shared_settled_state(o));
  rows.push_back(kernel_2d(o));
  std::fprintf(stderr, "\n");
  write_savings(o, rows);
  return 0;
}

}  // namespace

int run_savings(const BenchOptions& o) {
  return savings(o);
}

}  // namespace hopperflow::bench
