// bench accuracy: the time step and the neighbour-list settings against a fine reference, over
// seeds; and bench float: what single-precision positions would lose in this scene.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <utility>

#include "common/files.hpp"
#include "lab/lab.hpp"
#include "lab/shared.hpp"
#include "render/line_plot.hpp"

namespace hopperflow::bench {
namespace {

using nlohmann::json;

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

// The time steps compared, the first the reference.
std::vector<double> accuracy_time_steps(const BenchOptions& o) {
  return o.quick ? std::vector<double>{0.5e-6, 1e-6, 2e-6, 4e-6}
                 : std::vector<double>{0.25e-6, 0.5e-6, 1e-6, 2e-6, 4e-6};
}

constexpr double kGridStep = 1e-3;  // s: the grid the discharge curves are compared on

// Everything accuracy writes: the table (md), the closing choice of dt, the raw numbers and the
// series of its plots.
struct AccuracyReport {
  std::ostringstream md, choice;
  json raw = json::object();
  std::vector<render::Series> error_series, cost_series, skin_series;
  std::vector<std::pair<std::string, std::vector<render::Series>>> curve_plots;  // title, series
};

void time_step_header(const BenchOptions& o, double ref_dt, std::ostream& md) {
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
  md << "| case | dt (µs) | error of mean curve | noise (1 s.e.) | total runs | runs ended | mean "
        "t50 (ms) | Δ t50 (ms) | largest overlap | ns / particle-step | s / run |\n";
  md << "|---|---|---|---|---|---|---|---|---|---|---|\n";
}

// The seeds of one configuration reduced: mean discharge curve and its variance on the grid,
// t50 (mean over the seeds that reached it), total runs, how many ended unstable or escaped, and
// per seed the cost and overlap.
struct Stats {
  std::vector<double> mean, var;
  double t50 = 0.0;
  int reached = 0, total = 0, unstable = 0, escaped = 0;
  std::vector<double> ns, secs, overlap;
};

// The runs of one configuration, one per seed. A configuration is a time step; a negative one is
// that step with the pair contact law in single precision.
std::vector<dem::RunResult> run_seeds(const BenchOptions& o, const Case& c, const dem::Scene& base,
                                      double stable, double key) {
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
  return runs;
}

Stats reduce_seeds(const std::vector<dem::RunResult>& runs, std::size_t points) {
  Stats st;
  st.mean.assign(points, 0.0);
  st.var.assign(points, 0.0);
  for (std::size_t k = 0; k < points; ++k) {
    std::vector<double> v;
    v.reserve(runs.size());
    for (const dem::RunResult& r : runs)
      v.push_back(fraction_at(r, static_cast<double>(k) * kGridStep));
    st.mean[k] = mean(v);
    double sq = 0.0;
    for (double x : v) sq += (x - st.mean[k]) * (x - st.mean[k]);
    st.var[k] = sq / static_cast<double>(v.size() - 1);
  }
  std::vector<double> t50s;
  for (const dem::RunResult& r : runs) {
    if (r.t50) t50s.push_back(*r.t50 * 1e3);
    st.total += flow_class(r) == "total" ? 1 : 0;
    st.unstable += r.status == dem::RunStatus::unstable ? 1 : 0;
    st.escaped += r.status == dem::RunStatus::escaped ? 1 : 0;
    st.ns.push_back(r.ns_per_particle_step);
    st.secs.push_back(r.wall_seconds);
    st.overlap.push_back(r.max_overlap_ratio);
  }
  st.reached = static_cast<int>(t50s.size());
  st.t50 = mean(t50s);
  return st;
}

// A configuration's mean curve against the reference's (max over the grid): the error, and the
// standard error of the difference of the two means (what sampling alone would give).
struct Difference {
  double error = 0.0, noise = 0.0;
};

Difference difference(const Stats& st, const Stats& ref, int seeds) {
  Difference d;
  for (std::size_t k = 0; k < st.mean.size(); ++k) {
    d.error = std::max(d.error, std::abs(st.mean[k] - ref.mean[k]));
    d.noise = std::max(d.noise, std::sqrt((st.var[k] + ref.var[k]) / seeds));
  }
  return d;
}

// How a configuration's runs ended: "ok", or the count of each other status.
std::string endings(const Stats& st) {
  if (st.unstable == 0 && st.escaped == 0) return "ok";
  std::string out;
  if (st.unstable > 0) out = std::to_string(st.unstable) + " unstable";
  if (st.escaped > 0) out += (out.empty() ? "" : ", ") + std::to_string(st.escaped) + " escaped";
  return out;
}

// One row of the time-step table and its raw numbers.
void time_step_row(const BenchOptions& o, const Case& c, const std::string& label, bool is_ref,
                   const Stats& st, const Stats& ref, const Difference& d, AccuracyReport& rep) {
  rep.md << "| " << c.name << " | " << label << " | " << num(d.error) << " | " << num(d.noise)
         << " | " << st.total << "/" << o.seeds << " | " << endings(st) << " | " << num(st.t50, 1)
         << " (" << st.reached << ") | " << (is_ref ? std::string("–") : num(st.t50 - ref.t50, 1))
         << " | " << num(100 * *std::max_element(st.overlap.begin(), st.overlap.end()), 1)
         << " % | " << num(median(st.ns), 1) << " | " << num(median(st.secs), 1) << " |\n";
  rep.raw[c.name]["dt"][label] = {{"error", d.error},          {"noise", d.noise},
                                  {"total", st.total},         {"unstable", st.unstable},
                                  {"escaped", st.escaped},     {"t50_ms", st.t50},
                                  {"t50_reached", st.reached}, {"ns_per_particle_step", st.ns},
                                  {"seconds", st.secs},        {"max_overlap", st.overlap},
                                  {"mean_curve", st.mean}};
}

// The mean discharge curve of one time step, for the curves plot (dashed: the reference).
render::Series mean_curve_series(const Stats& st, double dt, bool is_ref, std::size_t colour) {
  render::Series curve{
      "dt " + num(dt * 1e6, 2) + " µs", {}, st.mean, render::palette(colour), is_ref};
  for (std::size_t k = 0; k < st.mean.size(); ++k)
    curve.x.push_back(static_cast<double>(k) * kGridStep);
  return curve;
}

// The seed-to-seed spread of the reference: max over the grid of the standard deviation.
double seed_spread(const Stats& ref) {
  double spread = 0.0;
  for (double v : ref.var) spread = std::max(spread, std::sqrt(v));
  return spread;
}

// The spread row of the table and the choice of dt for one case.
void time_step_summary(const Case& c, double ref_dt, double stable, double spread, double chosen,
                       AccuracyReport& rep) {
  rep.md << "| " << c.name << " | seed-to-seed spread at " << num(ref_dt * 1e6, 2) << " | "
         << num(spread) << " | | | | | | | | |\n";
  rep.raw[c.name]["seed_spread"] = spread;
  rep.choice << "- " << c.name
             << ": the cheapest dt whose mean-curve error is within the seed-to-seed spread ("
             << num(spread) << ") with as many total runs as the reference: **"
             << num(chosen * 1e6, 2) << " µs** (stability limit " << num(stable * 1e6, 2)
             << " µs)\n";
}

// The time steps of one case (colour ci): each over the seeds, against the reference.
void time_step_case(const BenchOptions& o, const Case& c, std::size_t ci,
                    const std::vector<double>& dts, AccuracyReport& rep) {
  const double ref_dt = dts.front();
  const dem::Scene base = load(o, "paper-2d", c.sets);
  const double stable = dem::stable_time_step(base);
  const std::size_t points = static_cast<std::size_t>(std::lround(base.t_end / kGridStep)) + 1;
  std::vector<double> configs = dts;
  configs.push_back(-1e-6);  // 1 µs with the pair law in single precision
  std::map<double, Stats> stats;
  for (double key : configs) stats[key] = reduce_seeds(run_seeds(o, c, base, stable, key), points);
  const Stats& ref = stats[ref_dt];
  const double spread = seed_spread(ref);
  render::Series err{c.tag, {}, {}, render::palette(ci), false};
  render::Series cost{c.tag, {}, {}, render::palette(ci), false};
  rep.curve_plots.push_back({c.name, {}});
  std::vector<render::Series>& curves = rep.curve_plots.back().second;
  double chosen = ref_dt, chosen_cost = std::numeric_limits<double>::infinity();
  for (double key : configs) {
    const double dt = std::abs(key);
    const bool single = key < 0.0;
    const Stats& st = stats[key];
    const Difference d = difference(st, ref, o.seeds);
    const double cost_s = median(st.secs);
    time_step_row(o, c, num(dt * 1e6, 2) + (single ? " float" : ""), key == ref_dt, st, ref, d,
                  rep);
    if (single) continue;  // in the table only: the plots are about dt
    if (dt != ref_dt) {
      err.x.push_back(cost_s);
      err.y.push_back(d.error);
    }
    cost.x.push_back(dt * 1e6);
    cost.y.push_back(cost_s);
    curves.push_back(mean_curve_series(st, dt, dt == ref_dt, curves.size()));
    if (dt != ref_dt && d.error <= spread && st.total == ref.total && cost_s < chosen_cost)
      chosen = dt, chosen_cost = cost_s;
  }
  time_step_summary(c, ref_dt, stable, spread, chosen, rep);
  rep.error_series.push_back(err);
  if (!err.x.empty()) {
    const double right = *std::max_element(err.x.begin(), err.x.end());
    rep.error_series.push_back({c.tag + ": seed spread",
                                {0.0, right * 1.05},
                                {spread, spread},
                                render::palette(ci),
                                true});
  }
  rep.cost_series.push_back(cost);
}

void skin_header(const BenchOptions& o, std::ostream& md) {
  md << "## Neighbour skin and rebuild rule (2D, dt = 1 µs, seed 1; cost: median of " << o.repeat
     << " runs)\n\n";
  md << "| case | skin (D) | rebuild | rebuilds | ns / particle-step | s / run | same run as skin "
        "0.2 D (the default) |\n";
  md << "|---|---|---|---|---|---|---|\n";
}

// One skin (in D) of one case: its cost over o.repeat runs, and whether the run is the same as
// the default's (`reference`, skin 0.2 D, reused as the first run at that skin).
void skin_row(const BenchOptions& o, const Case& c, const dem::Scene& base, double skin,
              const dem::RunResult& reference, render::Series& sk, AccuracyReport& rep) {
  dem::Scene s = base;
  s.skin = skin * base.d_max;
  dem::RunResult r = skin == 0.2 ? reference : run(s);
  std::vector<double> ns{r.ns_per_particle_step}, secs{r.wall_seconds};
  for (int k = 1; k < o.repeat; ++k) {
    const dem::RunResult again = run(s);
    ns.push_back(again.ns_per_particle_step);
    secs.push_back(again.wall_seconds);
  }
  rep.md << "| " << c.name << " | " << num(skin, 3) << " | half skin | " << r.rebuilds << " | "
         << num(median(ns), 1) << " | " << num(median(secs), 1) << " | "
         << (same_curve(r, reference) ? "bitwise" : "**differs**") << " |\n";
  sk.x.push_back(skin);
  sk.y.push_back(median(ns));
  rep.raw[c.name]["skin"][num(skin, 3)] = {
      {"ns_per_particle_step", ns}, {"rebuilds", r.rebuilds}, {"same", same_curve(r, reference)}};
  std::fprintf(stderr, "\rbench accuracy: %s, skin %.3f D          ", c.name.c_str(), skin);
}

// The default skin with the lists rebuilt every step against the half-skin rule, on a short run
// (to 50 ms after vibration starts).
void every_step_row(const Case& c, const dem::Scene& def, std::ostream& md) {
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

// Neighbour skin and the rebuild rule of one case (colour ci): cost, and whether the run changes
// at all.
void skin_case(const BenchOptions& o, const Case& c, std::size_t ci, AccuracyReport& rep) {
  const std::vector<double> skins{0.025, 0.05, 0.1, 0.2, 0.4};
  const dem::Scene base = load(o, "paper-2d", c.sets);
  dem::Scene def = base;
  def.skin = 0.2 * base.d_max;
  const dem::RunResult reference = run(def);
  render::Series sk{c.tag, {}, {}, render::palette(ci), false};
  for (double skin : skins) skin_row(o, c, base, skin, reference, sk, rep);
  if (!o.quick) every_step_row(c, def, rep.md);
  rep.skin_series.push_back(sk);
}

void write_accuracy_files(const BenchOptions& o, const std::vector<double>& dts,
                          const AccuracyReport& rep) {
  render::write_png({"Discharge-curve error against cost (2D, dt = " + num(dts.front() * 1e6, 2) +
                         "–" + num(dts.back() * 1e6, 0) + " µs)",
                     "wall time per run, s (single thread)",
                     "max |Δ fraction| vs reference, mean over seeds", rep.error_series},
                    out_path(o, "accuracy-error-cost.png"));
  render::write_png(
      {"Cost against time step (2D)", "dt, µs", "wall time per run, s", rep.cost_series},
      out_path(o, "accuracy-cost-dt.png"));
  for (std::size_t k = 0; k < rep.curve_plots.size(); ++k)
    render::write_png({"Mean of " + std::to_string(o.seeds) +
                           " seeds: " + rep.curve_plots[k].first + " (dashed: reference)",
                       "t, s", "discharged fraction", rep.curve_plots[k].second},
                      out_path(o, "accuracy-curves-" + accuracy_cases()[k].tag + ".png"));
  render::write_png({"Cost against neighbour skin (2D, dt = 1 µs)", "skin, D",
                     "ns per particle-step", rep.skin_series},
                    out_path(o, "accuracy-skin.png"));
  write_file(out_path(o, "accuracy.json"), rep.raw.dump(1) + "\n");
}

int accuracy(const BenchOptions& o) {
  prepare_out(o);
  const std::vector<double> dts = accuracy_time_steps(o);
  AccuracyReport rep;
  time_step_header(o, dts.front(), rep.md);
  std::size_t ci = 0;
  for (const Case& c : accuracy_cases()) time_step_case(o, c, ci++, dts, rep);
  rep.md << "\n" << rep.choice.str() << "\n";
  skin_header(o, rep.md);
  ci = 0;
  for (const Case& c : accuracy_cases()) skin_case(o, c, ci++, rep);
  rep.md << "\nfloat: the pair contact law in single precision (positions, geometry, walls and "
            "force sums "
            "in double); what float positions would lose: `hopperflow bench float`.\n\n";
  std::fprintf(stderr, "\n");
  publish(o, "accuracy.md", rep.md.str());
  if (!o.out.empty()) write_accuracy_files(o, dts, rep);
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

}  // namespace

int run_accuracy(const BenchOptions& o) {
  return accuracy(o);
}
int run_float_check(const BenchOptions& o) {
  return float_check(o);
}

}  // namespace hopperflow::bench
