// bench scaling: what a 3D run costs against N, per step of the discharge, and the exponent
// fitted on log-log.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include "common/files.hpp"
#include "lab/lab.hpp"
#include "lab/shared.hpp"
#include "render/line_plot.hpp"

namespace hopperflow::bench {
namespace {

using nlohmann::json;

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

}  // namespace

int run_scaling(const BenchOptions& o) {
  return scaling(o);
}

}  // namespace hopperflow::bench
