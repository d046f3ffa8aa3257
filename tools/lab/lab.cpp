// The benchmark experiments behind `hopperflow bench` (docs/performance.md): what the numerics
// cost and what they change, measured on this machine, single thread. The CLI is a thin front
// (tools/hopperflow/cmd_bench.cpp).
#include "lab/lab.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>
#include <numeric>
#include <sstream>

#include "common/files.hpp"
#include "common/format.hpp"
#include "common/input_error.hpp"
#include "dem/hopper.hpp"
#include "dem/impact.hpp"
#include "io/scene_json.hpp"
#include "io/schemas.hpp"
#include "render/line_plot.hpp"
#include "sweeps/bisection.hpp"

namespace hopperflow::bench {
namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

dem::Scene load(const BenchOptions& o, const std::string& name,
                const std::vector<std::string>& sets) {
  const std::string path = (std::filesystem::path(o.scenes) / (name + ".json")).string();
  if (!std::filesystem::exists(path))
    throw InputError("--scenes",
                     "no '" + path + "' (run from the repository root, or give the folder)");
  return io::scene_from_json(io::apply_overrides(io::read_json_file(path, "--scenes"), sets),
                             path + ":");
}

double median(std::vector<double> v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double mean(const std::vector<double>& v) {
  return v.empty() ? std::numeric_limits<double>::quiet_NaN()
                   : std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
}

// fixed() for tables, with a dash for what was not measured (NaN).
std::string num(double v, int digits = 3) {
  return std::isfinite(v) ? fixed(v, digits) : "–";
}

// A scene and the economies it runs with (default: every skip that changes nothing).
struct Setup {
  Setup(dem::Scene s, dem::Economies e = {}) : scene(std::move(s)), economies(e) {}  // NOLINT
  dem::Scene scene;
  dem::Economies economies;
};

dem::RunResult run(const Setup& s) {
  return dem::run_scene(s.scene, s.economies);
}

// The economies with the pair law in single precision or not (the experiment of accuracy).
dem::Economies single_precision(bool on) {
  dem::Economies e;
  e.single_precision_contacts = on;
  return e;
}

// Discharged fraction at time t from a run's curve (1 ms samples; the last value holds after
// the run stopped).
double fraction_at(const dem::RunResult& r, double t) {
  const auto& c = r.curve;
  if (c.empty()) return 0.0;
  if (t >= c.back().t) return c.back().fraction;
  const auto it = std::upper_bound(c.begin(), c.end(), t,
                                   [](double x, const dem::CurvePoint& p) { return x < p.t; });
  if (it == c.begin()) return c.front().fraction;
  const auto& b = *it;
  const auto& a = *(it - 1);
  return a.fraction + (b.fraction - a.fraction) * (t - a.t) / (b.t - a.t);
}

std::string flow_class(const dem::RunResult& r) {
  return std::string(
      sweeps::to_string(sweeps::classify(r.discharged_fraction, sweeps::Thresholds{})));
}

bool same_curve(const dem::RunResult& a, const dem::RunResult& b) {
  if (a.curve.size() != b.curve.size() || a.discharged != b.discharged || a.t50 != b.t50)
    return false;
  for (std::size_t k = 0; k < a.curve.size(); ++k)
    if (a.curve[k].fraction != b.curve[k].fraction ||
        a.curve[k].kinetic_energy != b.curve[k].kinetic_energy)
      return false;
  return true;
}

// Writes `text` to DIR/name (if --out) and to stdout.
void publish(const BenchOptions& o, const std::string& name, const std::string& text) {
  std::cout << text << std::flush;
  if (o.out.empty()) return;
  write_file((std::filesystem::path(o.out) / name).string(), text);
}

void prepare_out(const BenchOptions& o) {
  if (!o.out.empty()) make_out_dir(o.out);
}

std::string out_path(const BenchOptions& o, const std::string& name) {
  return (std::filesystem::path(o.out) / name).string();
}

// ---------------------------------------------------------------------------------------------
// accuracy: time step and neighbour-list settings against a fine reference

struct Case {
  std::string name;
  std::vector<std::string> sets;
  std::string tag;  // short, for legends and file names
};

std::vector<Case> accuracy_cases() {
  return {{"cohesionless B=12 D, f=0", {"B=12", "k_na=0", "f=0"}, "cohesionless"},
          {"cohesive vibrated B=14 D, h=3 D, f=50 Hz", {"B=14", "h=3", "f=50"}, "vibrated"}};
}

int accuracy(const BenchOptions& o) {
  prepare_out(o);
  const std::vector<double> dts = o.quick ? std::vector<double>{0.5e-6, 1e-6, 2e-6, 4e-6}
                                          : std::vector<double>{0.25e-6, 0.5e-6, 1e-6, 2e-6, 4e-6};
  const double ref_dt = dts.front();
  const std::vector<double> skins{0.025, 0.05, 0.1, 0.2, 0.4};
  std::ostringstream md;
  json raw = json::object();
  std::vector<render::Series> error_series, cost_series;
  std::vector<std::pair<std::string, std::vector<render::Series>>> curve_plots;
  md << "## Time step against error (2D, " << o.seeds << " seeds, reference dt = " << ref_dt * 1e6
     << " µs)\n\n";
  md << "Single runs are chaotic: the same seed at another dt is another sample. So the discharge "
        "curves are "
        "averaged over the seeds at each dt, and the error is max over t of |mean fraction(t) − "
        "mean "
        "fraction_ref(t)| (1 ms grid). Seed-to-seed spread: max over t of the standard deviation "
        "of "
        "single reference runs; noise: max over t of the standard error of the difference of the "
        "two means "
        "(what the error would be from sampling alone). t50: mean over the seeds that reached it. "
        "Cost: "
        "median over seeds, single thread, runs to the end (no early stop).\n\n";
  md << "| case | dt (µs) | error of mean curve | noise (1 s.e.) | total runs | mean t50 (ms) | Δ "
        "t50 (ms) | largest overlap | ns / particle-step | s / run |\n";
  md << "|---|---|---|---|---|---|---|---|---|---|\n";
  std::ostringstream choice;
  std::size_t ci = 0;
  const double grid_step = 1e-3;
  for (const Case& c : accuracy_cases()) {
    const dem::Scene base = load(o, "paper-2d", c.sets);
    const double stable = dem::stable_time_step(base);
    const std::size_t points = static_cast<std::size_t>(std::lround(base.t_end / grid_step)) + 1;
    struct Stats {
      std::vector<double> mean, var;
      double t50 = 0.0;
      int reached = 0, total = 0;
      std::vector<double> ns, secs, overlap;
    };
    // A configuration is a time step; a negative one is that step with the pair contact law in
    // single precision.
    std::vector<double> configs = dts;
    configs.push_back(-1e-6);
    std::map<double, Stats> stats;
    for (double key : configs) {
      const double dt = std::abs(key);
      std::vector<dem::RunResult> runs;
      for (int seed = 1; seed <= o.seeds; ++seed) {
        dem::Scene s = base;
        s.dt = dt;
        s.seed = static_cast<std::uint64_t>(seed);
        s.force_dt = dt > stable;
        std::fprintf(stderr, "\rbench accuracy: %s, dt = %.2f us%s, seed %d   ", c.name.c_str(),
                     dt * 1e6, key < 0.0 ? " float" : "", seed);
        runs.push_back(run({s, single_precision(key < 0.0)}));
      }
      Stats st;
      st.mean.assign(points, 0.0);
      st.var.assign(points, 0.0);
      for (std::size_t k = 0; k < points; ++k) {
        std::vector<double> v;
        for (const dem::RunResult& r : runs)
          v.push_back(fraction_at(r, static_cast<double>(k) * grid_step));
        st.mean[k] = mean(v);
        double sq = 0.0;
        for (double x : v) sq += (x - st.mean[k]) * (x - st.mean[k]);
        st.var[k] = sq / static_cast<double>(v.size() - 1);
      }
      std::vector<double> t50s;
      for (const dem::RunResult& r : runs) {
        if (r.t50) t50s.push_back(*r.t50 * 1e3);
        st.total += flow_class(r) == "total" ? 1 : 0;
        st.ns.push_back(r.ns_per_particle_step);
        st.secs.push_back(r.wall_seconds);
        st.overlap.push_back(r.max_overlap_ratio);
      }
      st.reached = static_cast<int>(t50s.size());
      st.t50 = mean(t50s);
      stats[key] = st;
    }
    const Stats& ref = stats[ref_dt];
    double spread = 0.0;
    for (double v : ref.var) spread = std::max(spread, std::sqrt(v));
    render::Series err{c.tag, {}, {}, render::palette(ci), false};
    render::Series cost{c.tag, {}, {}, render::palette(ci), false};
    curve_plots.push_back({c.name, {}});
    double chosen = ref_dt, chosen_cost = std::numeric_limits<double>::infinity();
    for (double key : configs) {
      const double dt = std::abs(key);
      const bool single = key < 0.0;
      const std::string label = num(dt * 1e6, 2) + (single ? " float" : "");
      const Stats& st = stats[key];
      double error = 0.0, noise = 0.0;
      for (std::size_t k = 0; k < points; ++k) {
        error = std::max(error, std::abs(st.mean[k] - ref.mean[k]));
        noise = std::max(noise, std::sqrt((st.var[k] + ref.var[k]) / o.seeds));
      }
      const double cost_s = median(st.secs);
      md << "| " << c.name << " | " << label << " | " << num(error) << " | " << num(noise) << " | "
         << st.total << "/" << o.seeds << " | " << num(st.t50, 1) << " (" << st.reached << ") | "
         << (key == ref_dt ? std::string("–") : num(st.t50 - ref.t50, 1)) << " | "
         << num(100 * *std::max_element(st.overlap.begin(), st.overlap.end()), 1) << " % | "
         << num(median(st.ns), 1) << " | " << num(cost_s, 1) << " |\n";
      raw[c.name]["dt"][label] = {{"error", error},
                                  {"noise", noise},
                                  {"total", st.total},
                                  {"t50_ms", st.t50},
                                  {"t50_reached", st.reached},
                                  {"ns_per_particle_step", st.ns},
                                  {"seconds", st.secs},
                                  {"max_overlap", st.overlap},
                                  {"mean_curve", st.mean}};
      if (single) continue;  // in the table only: the plots are about dt
      if (dt != ref_dt) {
        err.x.push_back(cost_s);
        err.y.push_back(error);
      }
      cost.x.push_back(dt * 1e6);
      cost.y.push_back(cost_s);
      render::Series curve{"dt " + num(dt * 1e6, 2) + " µs",
                           {},
                           st.mean,
                           render::palette(curve_plots.back().second.size()),
                           dt == ref_dt};
      for (std::size_t k = 0; k < points; ++k)
        curve.x.push_back(static_cast<double>(k) * grid_step);
      curve_plots.back().second.push_back(curve);
      if (dt != ref_dt && error <= spread && st.total == ref.total && cost_s < chosen_cost)
        chosen = dt, chosen_cost = cost_s;
    }
    md << "| " << c.name << " | seed-to-seed spread at " << num(ref_dt * 1e6, 2) << " | "
       << num(spread) << " | | | | | | | |\n";
    raw[c.name]["seed_spread"] = spread;
    choice << "- " << c.name
           << ": the cheapest dt whose mean-curve error is within the seed-to-seed spread ("
           << num(spread) << ") with as many total runs as the reference: **"
           << num(chosen * 1e6, 2) << " µs** (stability limit " << num(stable * 1e6, 2) << " µs)\n";
    error_series.push_back(err);
    if (!err.x.empty()) {
      const double right = *std::max_element(err.x.begin(), err.x.end());
      error_series.push_back({c.tag + ": seed spread",
                              {0.0, right * 1.05},
                              {spread, spread},
                              render::palette(ci),
                              true});
    }
    cost_series.push_back(cost);
    ++ci;
  }
  md << "\n" << choice.str() << "\n";

  // Neighbour skin and the rebuild rule: cost, and whether the run changes at all.
  md << "## Neighbour skin and rebuild rule (2D, dt = 1 µs, seed 1; cost: median of " << o.repeat
     << " runs)\n\n";
  md << "| case | skin (D) | rebuild | rebuilds | ns / particle-step | s / run | same run as skin "
        "0.2 D (the default) |\n";
  md << "|---|---|---|---|---|---|---|\n";
  std::vector<render::Series> skin_series;
  ci = 0;
  for (const Case& c : accuracy_cases()) {
    const dem::Scene base = load(o, "paper-2d", c.sets);
    dem::Scene def = base;
    def.skin = 0.2 * base.d_max;
    const dem::RunResult reference = run(def);
    render::Series sk{c.tag, {}, {}, render::palette(ci), false};
    auto row = [&](const std::string& skin, const std::string& rule, const dem::RunResult& r,
                   double ns, double secs) {
      md << "| " << c.name << " | " << skin << " | " << rule << " | " << r.rebuilds << " | "
         << num(ns, 1) << " | " << num(secs, 1) << " | "
         << (same_curve(r, reference) ? "bitwise" : "**differs**") << " |\n";
    };
    for (double skin : skins) {
      dem::Scene s = base;
      s.skin = skin * base.d_max;
      dem::RunResult r = skin == 0.2 ? reference : run(s);
      std::vector<double> ns{r.ns_per_particle_step}, secs{r.wall_seconds};
      for (int k = 1; k < o.repeat; ++k) {
        const dem::RunResult again = run(s);
        ns.push_back(again.ns_per_particle_step);
        secs.push_back(again.wall_seconds);
      }
      row(num(skin, 3), "half skin", r, median(ns), median(secs));
      sk.x.push_back(skin);
      sk.y.push_back(median(ns));
      raw[c.name]["skin"][num(skin, 3)] = {{"ns_per_particle_step", ns},
                                           {"rebuilds", r.rebuilds},
                                           {"same", same_curve(r, reference)}};
      std::fprintf(stderr, "\rbench accuracy: %s, skin %.3f D          ", c.name.c_str(), skin);
    }
    if (!o.quick) {
      dem::Scene every = def;
      every.t_end = std::min(every.t_end, every.t_vib + 0.05);
      dem::Economies each_step;
      each_step.rebuild_lists_on_half_skin_move = false;
      dem::Scene short_def = def;
      short_def.t_end = every.t_end;
      const dem::RunResult a = run({every, each_step}), b = run(short_def);
      md << "| " << c.name << " | 0.2 | every step (to t = " << num(every.t_end, 2) << " s) | "
         << a.rebuilds << " | " << num(a.ns_per_particle_step, 1) << " | " << num(a.wall_seconds, 1)
         << " | " << (same_curve(a, b) ? "bitwise" : "**differs**")
         << " (half-skin rule: " << num(b.ns_per_particle_step, 1) << " ns) |\n";
    }
    skin_series.push_back(sk);
    ++ci;
  }
  md << "\nfloat: the pair contact law in single precision (positions, geometry, walls and force "
        "sums "
        "in double); what float positions would lose: `hopperflow bench float`.\n\n";
  std::fprintf(stderr, "\n");
  publish(o, "accuracy.md", md.str());
  if (!o.out.empty()) {
    render::write_png({"Discharge-curve error against cost (2D, dt = " + num(dts.front() * 1e6, 2) +
                           "–" + num(dts.back() * 1e6, 0) + " µs)",
                       "wall time per run, s (single thread)",
                       "max |Δ fraction| vs reference, mean over seeds", error_series},
                      out_path(o, "accuracy-error-cost.png"));
    render::write_png(
        {"Cost against time step (2D)", "dt, µs", "wall time per run, s", cost_series},
        out_path(o, "accuracy-cost-dt.png"));
    for (std::size_t k = 0; k < curve_plots.size(); ++k)
      render::write_png({"Mean of " + std::to_string(o.seeds) + " seeds: " + curve_plots[k].first +
                             " (dashed: reference)",
                         "t, s", "discharged fraction", curve_plots[k].second},
                        out_path(o, "accuracy-curves-" + accuracy_cases()[k].tag + ".png"));
    render::write_png({"Cost against neighbour skin (2D, dt = 1 µs)", "skin, D",
                       "ns per particle-step", skin_series},
                      out_path(o, "accuracy-skin.png"));
    write_file(out_path(o, "accuracy.json"), raw.dump(1) + "\n");
  }
  return 0;
}

// ---------------------------------------------------------------------------------------------
// float: what single precision would do to this scene's positions and overlaps

// Spacing of floats around |x|.
double float_ulp(double x) {
  const float f = static_cast<float>(std::abs(x));
  return static_cast<double>(std::nextafter(f, std::numeric_limits<float>::infinity()) - f);
}

int float_check(const BenchOptions& o) {
  prepare_out(o);
  struct State {
    std::string name;
    std::vector<std::string> sets;
    double t;  // s
  };
  const std::vector<State> states{
      {"settled fill at t_open, B=14 D", {"B=14", "h=3", "f=50"}, 0.05},
      {"arch, B=10 D unvibrated, t = 0.3 s", {"B=10", "f=0"}, 0.3},
      {"flowing, B=14 D, h=3 D, f=50 Hz, t = 0.15 s", {"B=14", "h=3", "f=50"}, 0.15}};
  std::ostringstream md;
  md << "## Single precision: what float positions would resolve (2D, dt = 1 µs)\n\n"
        "Float spacing = the gap between adjacent floats at the particle's coordinates (about "
        "1.2e-10 m at "
        "1 mm). A step v dt below half a spacing is lost entirely when added to a float "
        "position.\n\n";
  md << "| state | particles | median v dt, in spacings | v dt below half a spacing | contacts | "
        "median overlap, in spacings | overlaps under 10 spacings |\n"
        "|---|---|---|---|---|---|---|\n";
  for (const State& st : states) {
    const dem::Scene s = load(o, "paper-2d", st.sets);
    dem::HopperRun<2> r(s);
    r.advance_to(st.t);
    const auto& p = r.system().particles();
    auto spacing = [&](std::size_t i) {
      return std::max(float_ulp(p.x[i].x()), float_ulp(p.x[i].y()));
    };
    std::vector<double> step_ratio, overlap_ratio;
    int lost = 0, tiny = 0;
    for (std::size_t i = 0; i < p.size(); ++i) {
      const double step = p.v[i].norm() * s.dt;
      step_ratio.push_back(step / spacing(i));
      lost += step < 0.5 * spacing(i) ? 1 : 0;
    }
    for (const auto& pr : r.system().pairs()) {
      const std::size_t i = static_cast<std::size_t>(pr.i), j = static_cast<std::size_t>(pr.j);
      const double delta = p.radius[i] + p.radius[j] - (p.x[i] - p.x[j]).norm();
      if (delta <= 0.0) continue;
      overlap_ratio.push_back(delta / spacing(i));
      tiny += delta < 10.0 * spacing(i) ? 1 : 0;
    }
    const double n = std::max<double>(1.0, static_cast<double>(p.size()));
    const double m = std::max<double>(1.0, static_cast<double>(overlap_ratio.size()));
    md << "| " << st.name << " | " << p.size() << " | " << num(median(step_ratio), 1) << " | "
       << num(100.0 * lost / n, 1) << " % | " << overlap_ratio.size() << " | "
       << num(median(overlap_ratio), 0) << " | " << num(100.0 * tiny / m, 1) << " % |\n";
  }
  md << "\n";
  publish(o, "float.md", md.str());
  return 0;
}

// ---------------------------------------------------------------------------------------------
// savings: each shortcut off and on, side by side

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

int savings(const BenchOptions& o) {
  prepare_out(o);
  std::vector<Saving> rows;
  const std::vector<std::string> vibrated{"B=14", "h=3", "f=50"};
  // expect_same: the shortcut must give bitwise the same run; otherwise (removal reorders the
  // force sums, an early stop shortens the run) the class and t90 are compared.
  auto measure = [&](Saving sv, const Setup& before, const Setup& after, bool expect_same) {
    dem::RunResult a, b;
    for (int k = 0; k < o.repeat;
         ++k) {  // alternate the order, so drift in the machine's speed is shared
      if (k % 2 == 0) {
        a = run(before), b = run(after);
      } else {
        b = run(after), a = run(before);
      }
      sv.before.push_back(a.wall_seconds);
      sv.after.push_back(b.wall_seconds);
      std::fprintf(stderr, "\rbench savings: %s (%d/%d)          ", sv.what.c_str(), k + 1,
                   o.repeat);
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
    rows.push_back(sv);
  };
  {
    dem::Scene s = load(o, "paper-2d", vibrated);
    s.stop_fraction = 1.0;
    dem::Economies off;
    off.drop_discharged_particles = false;
    measure({"discharged particles removed", "2D B=14 h=3 f=50, to empty", "", {}, {}}, {s, off}, s,
            false);
  }
  {
    dem::Scene s = load(o, "paper-2d", vibrated);
    dem::Scene full = s, stop = s;
    full.stop_fraction = 1.0;
    stop.stop_fraction = 0.9;
    measure({"stop once the class is total (0.9)", "2D B=14 h=3 f=50", "", {}, {}}, full, stop,
            false);
  }
  {
    dem::Scene s = load(o, "paper-2d", {"B=12", "k_na=0", "f=0"});
    dem::Economies off;
    off.cohesionless_kernel_when_dry = false;
    measure({"no cohesion work when k_na = 0", "2D B=12 k_na=0 f=0", "", {}, {}}, {s, off}, s,
            true);
  }
  {
    dem::Scene s = load(o, "paper-2d", vibrated);
    dem::Economies off;
    off.vibrator_contacts_within_reach = false;
    measure({"vibrator contacts only within reach", "2D B=14 h=3 f=50", "", {}, {}}, {s, off}, s,
            true);
  }
  {
    dem::Scene s = load(o, "paper-2d", vibrated);
    s.t_end = s.t_vib + 0.05;
    dem::Economies off;
    off.rebuild_lists_on_half_skin_move = false;
    measure(
        {"neighbour lists rebuilt only when needed", "2D B=14 h=3 f=50, to t = 0.15 s", "", {}, {}},
        {s, off}, s, true);
  }
  {  // The cell's settled state shared between the frequencies of a bisection.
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
      std::fprintf(stderr, "\rbench savings: %s (%d/%d)          ", sv.what.c_str(), k + 1,
                   o.repeat);
    }
    sv.check = same ? "every probe bitwise the same" : "**probes differ**";
    rows.push_back(sv);
  }
  {  // The 2D kernel against the 3D kernel on the same 2D state.
    const dem::Scene s = load(o, "paper-2d", vibrated);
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
      std::fprintf(stderr, "\rbench savings: %s (%d/%d)          ", sv.what.c_str(), k + 1,
                   o.repeat);
    }
    sv.check = "largest position difference 2D vs 3D: " + num(worst / s.d_max * 1e6, 3) + " µD";
    rows.push_back(sv);
  }
  std::fprintf(stderr, "\n");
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
  return 0;
}

// ---------------------------------------------------------------------------------------------
// scaling: cost of a 3D run against N

int scaling(const BenchOptions& o) {
  prepare_out(o);
  std::ostringstream md;
  md << "## Cost against N (3D, single thread, " << o.steps << " steps after the gate opens)\n\n";
  md << "| N | fill steps | fill, s | discharge ns / particle-step | discharge s / step | whole "
        "run, s |\n|---|---|---|---|---|---|\n";
  std::vector<double> logn, logt;
  render::Series per_step{"discharge: s per step", {}, {}, render::palette(0), false};
  json raw = json::array();
  for (int n : o.sizes) {
    dem::Scene s = load(o, "paper-3d", {"N=" + std::to_string(n), "f=0"});
    // Long enough for the fill to enter and fall: its rows, then a fall through the hopper.
    const dem::Fill fill = dem::plan_fill(s);
    s.t_open = std::max(s.t_open, 0.05 + 4e-3 * static_cast<double>(fill.rows.size()) +
                                      std::sqrt(2.0 * fill.wall_height / s.g));
    s.t_vib = s.t_end = s.t_open + static_cast<double>(o.steps) * s.dt;
    const auto start = Clock::now();
    const dem::RunResult r = run(s);
    const double whole = std::chrono::duration<double>(Clock::now() - start).count();
    const double discharge_s = r.discharge_ns_per_particle_step * 1e-9 * r.N;
    const double fill_s = r.wall_seconds - discharge_s * static_cast<double>(o.steps);
    md << "| " << r.N << " | " << std::lround(s.t_open / s.dt) << " | " << num(fill_s, 1) << " | "
       << num(r.discharge_ns_per_particle_step, 1) << " | " << num(discharge_s * 1e3, 3) << " ms | "
       << num(whole, 1) << " |\n";
    logn.push_back(std::log(static_cast<double>(r.N)));
    logt.push_back(std::log(discharge_s));
    per_step.x.push_back(r.N);
    per_step.y.push_back(discharge_s * 1e6);
    if (!r.fill_complete)
      std::fprintf(stderr,
                   "\nbench scaling: note: only %d of %d particles entered by t_open = %.3f s\n",
                   r.N, n, s.t_open);
    raw.push_back({{"N", r.N},
                   {"N_requested", n},
                   {"fill_complete", r.fill_complete},
                   {"t_open", s.t_open},
                   {"discharge_ns_per_particle_step", r.discharge_ns_per_particle_step},
                   {"whole_seconds", whole}});
    std::fprintf(stderr, "\rbench scaling: N = %d done          ", n);
  }
  std::fprintf(stderr, "\n");
  // Least squares on log t = a + b log N.
  const double mx = mean(logn), my = mean(logt);
  double sxy = 0.0, sxx = 0.0;
  for (std::size_t k = 0; k < logn.size(); ++k)
    sxy += (logn[k] - mx) * (logt[k] - my), sxx += (logn[k] - mx) * (logn[k] - mx);
  const double exponent = sxx > 0 ? sxy / sxx : std::numeric_limits<double>::quiet_NaN();
  md << "\nCost of a step grows as **N^" << num(exponent, 3)
     << "** (least squares on log–log, N = " << o.sizes.front() << "–" << o.sizes.back()
     << ").\n\n";
  publish(o, "scaling.md", md.str());
  if (!o.out.empty()) {
    per_step.label = "discharge: µs per step";
    render::Series linear{"proportional to N, from the smallest", {}, {}, render::palette(1), true};
    if (!per_step.x.empty()) {
      linear.x = {per_step.x.front(), per_step.x.back()};
      linear.y = {per_step.y.front(), per_step.y.front() * per_step.x.back() / per_step.x.front()};
    }
    render::write_png({"Cost of a step against N (3D), fitted exponent " + num(exponent, 3),
                       "N",
                       "µs per step",
                       {per_step, linear}},
                      out_path(o, "scaling.png"));
    write_file(out_path(o, "scaling.json"),
               json{{"exponent", exponent}, {"runs", raw}}.dump(1) + "\n");
  }
  return 0;
}

// ---------------------------------------------------------------------------------------------
// stress: numerically hard scenes must end in a clear status

struct StressCase {
  std::string name, scene;
  std::vector<std::string> sets;
  double dt_factor = 0.0;  // > 0: dt = factor x the stability limit (force_dt past 1)
};

int stress(const BenchOptions& o) {
  prepare_out(o);
  const std::vector<StressCase> cases{
      {"dt at the stability limit", "paper-2d", {"B=14", "h=3", "f=50"}, 1.0},
      {"dt 1.5 x the stability limit", "paper-2d", {"B=14", "h=3", "f=50"}, 1.5},
      {"dt 3 x the stability limit", "paper-2d", {"B=14", "h=3", "f=50"}, 3.0},
      {"k_na ten times the paper's (2.5 N/m)", "paper-2d", {"k_na=2.5"}, 0.0},
      {"f = 500 Hz, A = 2 D (R_vib = 2.5 D)",
       "paper-2d",
       {"f=500", "A=2", "R_vib=2.5", "h=3"},
       0.0},
      {"deep fill: N = 3000", "paper-2d", {"N=3000", "t_open=0.1", "t_vib=0.15", "t_end=0.4"}, 0.0},
      {"over-filled: N = 2000 under a 20 D wall",
       "paper-2d",
       {"N=2000", "wall_height=20", "h=3"},
       0.0},
      {"dropped at 0.5 m/s", "paper-2d", {"fill_speed=0.5"}, 0.0},
      {"dropped at 2 m/s", "paper-2d", {"fill_speed=2"}, 0.0},
      {"dropped at 10 m/s", "paper-2d", {"fill_speed=10"}, 0.0},
      {"3D, N = 5000, W = 10 D", "paper-3d", {"N=5000", "W=10", "h=3"}, 0.0},
  };
  std::ostringstream md;
  md << "## Stress suite (single thread)\n\n| case | status | diagnostic | discharged | largest "
        "overlap | all finite | s |\n|---|---|---|---|---|---|---|\n";
  int bad = 0;
  for (const StressCase& c : cases) {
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
    const bool clear =
        (r.status == dem::RunStatus::ok && r.diagnostic.empty()) ||
        ((r.status == dem::RunStatus::unstable || r.status == dem::RunStatus::escaped) &&
         !r.diagnostic.empty());
    if (!finite || !clear) ++bad;
    std::string note = r.diagnostic;
    if (!r.fill_complete)
      note += (note.empty() ? "" : "; ") + std::string("fill incomplete at t_open (") +
              std::to_string(r.N) + " of " + std::to_string(r.N_requested) + " in)";
    else if (!r.fill_settled)
      note += (note.empty() ? "" : "; ") + std::string("fill not settled at t_open");
    md << "| " << c.name << " | " << dem::to_string(r.status) << " | " << note << " | "
       << num(r.discharged_fraction, 3) << " | " << num(100.0 * r.max_overlap_ratio, 1) << " % | "
       << (finite ? "yes" : "**no**") << " | " << num(r.wall_seconds, 1) << " |\n";
  }
  std::fprintf(stderr, "\n");
  md << "\n"
     << (bad == 0 ? "Every case ended ok or unstable with a diagnostic, all numbers finite.\n"
                  : std::to_string(bad) +
                        " case(s) ended without a clear status or with non-finite numbers.\n")
     << "\n";
  publish(o, "stress.md", md.str());
  return bad == 0 ? 0 : 1;
}

// ---------------------------------------------------------------------------------------------
// impact: the one error free of chaos, what the integrator makes of a single head-on impact

int impact(const BenchOptions& o) {
  prepare_out(o);
  const dem::Scene s = load(o, "paper-2d", {});
  dem::SystemSettings set = dem::system_settings(s);
  set.particle_law.k_na = 0.0;
  const double r = 0.5 * s.d_mean;
  const double m = s.rho * 4.0 / 3.0 * std::numbers::pi * r * r * r;
  constexpr int kPhases = 64;
  std::ostringstream md;
  json raw = json::object();
  md << "## A single impact against the analytic spring-dashpot (mean particles, 0.1 m/s)\n\n"
        "Head-on, no gravity, no cohesion; pair: both particles at 0.1 m/s, wall: one particle at "
        "0.1 m/s on a "
        "flat wall. e is the ratio of separation to approach speed. A step sees the contact begin "
        "at some "
        "fraction of a step, and e depends on it: each row is "
     << kPhases
     << " impacts whose contacts begin at evenly spread fractions, with the mean and the "
        "range.\n\n";
  for (const bool wall : {false, true}) {
    const dem::SpringDashpot exact = dem::spring_dashpot(s.k_n, s.c_n, wall ? m : 0.5 * m);
    md << "### " << (wall ? "Particle-wall" : "Particle-particle")
       << ": analytic e = " << num(exact.restitution, 4) << ", contact time "
       << num(exact.contact_time * 1e6, 2) << " µs\n\n"
       << "| dt (µs) | steps per contact | mean e | error of mean e | range of e | mean contact "
          "time (µs) |\n"
          "|---|---|---|---|---|---|\n";
    for (double key :
         {0.01e-6, 0.25e-6, 0.5e-6, 1e-6, 2e-6, 4e-6, -1e-6}) {  // negative: float contacts
      const double dt = std::abs(key);
      dem::SystemSettings with = set;
      with.economies.single_precision_contacts = key < 0.0;
      if (wall && with.economies.single_precision_contacts) continue;  // walls are always double
      const dem::ImpactSpread im = dem::over_phases(
          [&](double phase) {
            return wall ? dem::wall_impact(with, r, s.rho, 0.1, dt, phase)
                        : dem::pair_impact(with, r, s.rho, 0.1, dt, phase);
          },
          kPhases);
      auto err = [&](double e) {
        return num(100.0 * (e - exact.restitution) / exact.restitution, 1) + " %";
      };
      const std::string label = num(dt * 1e6, 2) + (key < 0.0 ? " float" : "");
      md << "| " << label << " | " << num(exact.contact_time / dt, 1) << " | "
         << num(im.mean.restitution, 4) << " | " << err(im.mean.restitution) << " | "
         << err(im.low.restitution) << " to " << err(im.high.restitution) << " | "
         << num(im.mean.contact_time * 1e6, 2) << " |\n";
      raw[wall ? "wall" : "pair"][label] = {{"mean_restitution", im.mean.restitution},
                                            {"lowest_restitution", im.low.restitution},
                                            {"highest_restitution", im.high.restitution},
                                            {"mean_contact_time", im.mean.contact_time}};
    }
    md << "\n";
  }
  publish(o, "impact.md", md.str());
  if (!o.out.empty()) write_file(out_path(o, "impact.json"), raw.dump(1) + "\n");
  return 0;
}

}  // namespace

int run_accuracy(const BenchOptions& o) {
  return accuracy(o);
}
int run_float_check(const BenchOptions& o) {
  return float_check(o);
}
int run_savings(const BenchOptions& o) {
  return savings(o);
}
int run_scaling(const BenchOptions& o) {
  return scaling(o);
}
int run_stress(const BenchOptions& o) {
  return stress(o);
}
int run_impact(const BenchOptions& o) {
  return impact(o);
}

}  // namespace hopperflow::bench
