// bench scaling: what a 3D step costs against N, on how many threads and with which pair kernel.
// Every size is filled once (on the most threads asked for: the state is the same at any count),
// then timed windows of the discharge phase, all sizes, thread counts and kernels taking turns,
// from those states: medians.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include "common/files.hpp"
#include "common/format.hpp"
#include "dem/pair_lanes.hpp"
#include "lab/lab.hpp"
#include "lab/shared.hpp"
#include "render/line_plot.hpp"

namespace hopperflow::bench {
namespace {

using nlohmann::json;

constexpr int kReferenceN = 2500;  // the paper's slab: the size the others are compared with

// One timed column: a thread count with a pair kernel. Kernels outer, thread counts inner.
struct Variant {
  int threads = 1;
  dem::PairKernel kernel = dem::PairKernel::scalar;
  std::string label;
};

std::vector<Variant> variants_of(const BenchOptions& o) {
  const std::vector<dem::PairKernel> kernels = kernels_asked(o);
  std::vector<Variant> v;
  for (dem::PairKernel k : kernels)
    for (int t : o.threads)
      v.push_back({t, k,
                   std::to_string(t) + (t == 1 ? " thread" : " threads") +
                       (kernels.size() > 1 ? std::string(", ") + dem::pair_kernel_name(k) : "")});
  return v;
}

// Resident memory of this process, bytes (Linux /proc/self/statm; 0 where it cannot be read).
double resident_bytes() {
  std::ifstream statm("/proc/self/statm");
  double total = 0.0, resident = 0.0;
  if (!(statm >> total >> resident)) return 0.0;
  return resident * static_cast<double>(sysconf(_SC_PAGESIZE));
}

// The slab grows with N in all three directions: depth W = 5 D (N / 2500)^(1/3), so that the
// hopper's height grows alike and the share of particles at a wall falls as it would in a larger
// hopper; at least 2 D. An explicit --set W=... wins.
std::string slab_depth(int n) {
  const double w = std::max(2.0, 5.0 * std::cbrt(static_cast<double>(n) / kReferenceN));
  return "W=" + fixed(std::round(w * 10.0) / 10.0, 1);
}

struct Size {
  dem::Scene scene;
  dem::HopperRun<3> filled;
  int rows = 0, fill_threads = 1;
  double fill_seconds = 0.0, memory_bytes = 0.0;
  std::vector<std::vector<double>> ns;  // per variant, per window: ns / particle-step
  std::vector<double> window_end_x;     // the first variant's positions after its window
  bool same_at_all_counts = true;
  bool settled = false;  // complete and at rest when the gate opened (RunResult::fill_settled)
  double within = 0.0, touching = 0.0;  // pairs within reach and touching per particle, at t_open
};

// Whether --set gives the field `key` (NAME=VALUE).
bool sets_field(const BenchOptions& o, const std::string& key) {
  return std::any_of(o.sets.begin(), o.sets.end(),
                     [&](const std::string& s) { return s.rfind(key + "=", 0) == 0; });
}

// The scene of one size: the paper's slab with N particles, unvibrated (the window lies after the
// gate opens and before vibration), t_open long enough for rows poured from the top to enter and
// fall. An explicit --set t_open=... wins (a heap fill, `fill_placement=heap`, is in sooner); the
// table says whether each bed was at rest when its gate opened.
dem::Scene size_scene(const BenchOptions& o, int n, long steps, int& rows) {
  std::vector<std::string> sets{"N=" + std::to_string(n), "f=0", slab_depth(n)};
  sets.insert(sets.end(), o.sets.begin(), o.sets.end());
  dem::Scene s = load(o, "paper-3d", sets);
  const dem::Fill fill = dem::plan_fill(s);
  rows = static_cast<int>(fill.rows.size());
  if (!sets_field(o, "t_open"))
    s.t_open = std::max(s.t_open, 0.05 + 4e-3 * static_cast<double>(fill.rows.size()) +
                                      std::sqrt(2.0 * fill.wall_height / s.g));
  s.t_vib = s.t_end = s.t_open + static_cast<double>(steps) * s.dt;
  return s;
}

std::vector<double> positions(const dem::HopperRun<3>& run) {
  std::vector<double> out;
  for (const auto& x : run.system().particles().x) out.insert(out.end(), {x[0], x[1], x[2]});
  return out;
}

// One window from the filled state on a variant's threads and kernel: ns per particle-step.
double time_window(Size& size, const Variant& variant, bool first_count, bool check) {
  dem::HopperRun<3> run = size.filled;
  run.set_threads(variant.threads);
  dem::set_pair_kernel(variant.kernel);
  const double before = run.result().particle_steps;
  const auto start = Clock::now();
  run.advance_to(size.scene.t_end);
  const double wall = std::chrono::duration<double>(Clock::now() - start).count();
  if (check) {
    if (first_count) {
      size.window_end_x = positions(run);
      size.settled = run.result().fill_settled;
    } else
      size.same_at_all_counts = size.same_at_all_counts && positions(run) == size.window_end_x;
  }
  return wall * 1e9 / (run.result().particle_steps - before);
}

std::string range(const std::vector<double>& v) {
  const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
  return num(*lo, 1) + "–" + num(*hi, 1);
}

// Every size of --sizes filled once, on `threads` threads where they pay, with room for the timings
// of `columns` variants.
std::vector<Size> fill_sizes(const BenchOptions& o, int threads, std::size_t columns) {
  std::vector<Size> sizes;
  sizes.reserve(o.sizes.size());
  for (int n : o.sizes) {
    int rows = 0;
    const dem::Scene scene = size_scene(o, n, o.steps, rows);
    std::fprintf(stderr, "bench scaling: N = %d, W = %.1f D, %d rows: filling to t_open = %.3f s\n",
                 n, scene.W / scene.d_max, rows, scene.t_open);
    const double rss = resident_bytes();
    const auto start = Clock::now();
    dem::HopperRun<3> run(scene);
    const int fill_threads = n >= kThreadsPayFrom ? threads : 1;
    run.set_threads(fill_threads);
    dem::RunHooks<3> hooks;
    hooks.on_progress = [&](double t, double) {
      std::fprintf(stderr, "\rbench scaling: N = %d: t = %.3f of %.3f s, %zu particles in   ", n, t,
                   scene.t_open, run.system().particles().size());
    };
    run.advance_to(scene.t_open, hooks);
    std::fprintf(stderr, "\n");
    const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
    const dem::RunResult r = run.result();
    if (r.N < n)
      std::fprintf(stderr, "bench scaling: note: only %d of %d particles entered by t_open\n", r.N,
                   n);
    sizes.push_back({scene, std::move(run), rows, fill_threads, seconds, 0.0, {}, {}, true, false});
    Size& size = sizes.back();
    size.memory_bytes = (resident_bytes() - rss) / std::max(1, r.N);
    const auto counts = size.filled.system().pair_counts();
    size.within = static_cast<double>(counts.within) / std::max(1, r.N);
    size.touching = static_cast<double>(counts.touching) / std::max(1, r.N);
    size.ns.resize(columns);
  }
  return sizes;
}

// The table's header: one column per variant, the cost against the reference size for each
// kernel, and each variant after the first against the first.
std::string table_header(const BenchOptions& o, const std::vector<Variant>& v, int reference_n) {
  std::ostringstream md;
  md << "## Cost against N (3D, " << o.steps << " steps after the gate opens, median of "
     << o.repeat << " windows, sizes, thread counts and kernels taking turns; pair kernel "
     << (o.kernels.empty() ? dem::pair_kernel_name(v.front().kernel) : "as the columns say")
     << ")\n\n";
  md << "| N | W (D) | skin (D) | fill rows | fill, s (threads) | settled at t_open | pairs within "
        "reach / touching, per particle | memory, B / particle |";
  std::size_t more = 0;
  for (const Variant& x : v) md << " ns / particle-step, " << x.label << " |", ++more;
  for (std::size_t c = 0; c < v.size(); ++c)
    if (c == 0 || v[c].kernel != v[c - 1].kernel)
      md << " against N = " << reference_n
         << (v.size() > o.threads.size() ? ", " + std::string(dem::pair_kernel_name(v[c].kernel))
                                         : "")
         << " |",
          ++more;
  for (std::size_t c = 1; c < v.size(); ++c)
    md << " " << v[c].label << ": speed-up against " << v[0].label << " |", ++more;
  if (v.size() > 1) md << " same state in every column |", ++more;
  md << "\n|---|---|---|---|---|---|---|---|";
  for (std::size_t c = 0; c < more; ++c) md << "---|";
  md << "\n";
  return md.str();
}

// The plot of the cost of a step against N on each thread count, with the line proportional to N
// from the smallest size on the first count.
void write_plot(const BenchOptions& o, const std::vector<Variant>& v,
                const std::vector<Size>& sizes, double exponent) {
  std::vector<render::Series> curves;
  for (std::size_t c = 0; c < v.size(); ++c) {
    render::Series curve{v[c].label, {}, {}, render::palette(c == 0 ? 0 : c + 1), false};
    for (const Size& size : sizes) {
      const double n = size.filled.result().N;
      curve.x.push_back(n);
      curve.y.push_back(median(size.ns[c]) * n * 1e-3);
    }
    curves.push_back(std::move(curve));
  }
  render::Series linear{"proportional to N", {}, {}, render::palette(1), true};
  const render::Series& first = curves.front();
  if (!first.x.empty()) {
    linear.x = {first.x.front(), first.x.back()};
    linear.y = {first.y.front(), first.y.front() * first.x.back() / first.x.front()};
  }
  curves.push_back(linear);
  render::write_png({"Cost of a step against N (3D), fitted exponent " + num(exponent, 3) + " (" +
                         curves.front().label + ")",
                     "N", "µs per step", std::move(curves)},
                    out_path(o, "scaling.png"));
}

// A size's row of the table: its bed, each column's median and range, the cost against the
// reference size for each kernel, each column against the first, and whether the states agree.
std::string table_row(const Size& size, const Size& ref, const std::vector<Variant>& v) {
  std::ostringstream md;
  const int n = size.filled.result().N;
  const double ns = median(size.ns[0]);
  const double D = size.scene.d_max;
  md << "| " << n << " | " << num(size.scene.W / D, 1) << " | "
     << num(size.scene.neighbour_skin() / D, 2) << " | " << size.rows << " | "
     << num(size.fill_seconds, 1) << " (" << size.fill_threads << ") | "
     << (size.settled ? "yes" : "no") << " | " << num(size.within, 2) << " / "
     << num(size.touching, 2) << " | " << std::lround(size.memory_bytes) << " |";
  for (const auto& w : size.ns) md << " " << num(median(w), 1) << " (" << range(w) << ") |";
  for (std::size_t c = 0; c < v.size(); ++c)
    if (c == 0 || v[c].kernel != v[c - 1].kernel)
      md << " " << num(median(size.ns[c]) / median(ref.ns[c]), 2) << " |";
  for (std::size_t c = 1; c < v.size(); ++c) md << " " << num(ns / median(size.ns[c]), 2) << "x |";
  if (v.size() > 1) md << " " << (size.same_at_all_counts ? "yes" : "**no**") << " |";
  md << "\n";
  return md.str();
}

json row_json(const BenchOptions& o, const Size& size, const std::vector<std::string>& labels) {
  const double D = size.scene.d_max;
  return {{"N", size.filled.result().N},
          {"N_requested", size.scene.N},
          {"W_D", size.scene.W / D},
          {"skin_D", size.scene.neighbour_skin() / D},
          {"fill_settled", size.settled},
          {"t_open", size.scene.t_open},
          {"fill_seconds", size.fill_seconds},
          {"fill_threads", size.fill_threads},
          {"pairs_within_reach_per_particle", size.within},
          {"pairs_touching_per_particle", size.touching},
          {"memory_bytes_per_particle", size.memory_bytes},
          {"threads", o.threads},
          {"columns", labels},
          {"ns_per_particle_step", size.ns},
          {"same_at_all_counts", size.same_at_all_counts}};
}

int scaling(const BenchOptions& o) {
  prepare_out(o);
  const std::vector<Variant> v = variants_of(o);
  const dem::PairKernel chosen = dem::pair_kernel();
  std::vector<Size> sizes =
      fill_sizes(o, *std::max_element(o.threads.begin(), o.threads.end()), v.size());
  for (int k = 0; k < o.repeat; ++k)
    for (Size& size : sizes)
      for (std::size_t c = 0; c < v.size(); ++c) {
        size.ns[c].push_back(time_window(size, v[c], c == 0, k == 0));
        std::fprintf(stderr, "\rbench scaling: window %d of %d, N = %d, %s      ", k + 1, o.repeat,
                     size.filled.result().N, v[c].label.c_str());
      }
  std::fprintf(stderr, "\n");
  dem::set_pair_kernel(chosen);

  const auto reference = std::find_if(sizes.begin(), sizes.end(),
                                      [](const Size& s) { return s.scene.N == kReferenceN; });
  const Size& ref = reference != sizes.end() ? *reference : sizes.front();
  std::ostringstream md;
  md << table_header(o, v, ref.filled.result().N);
  std::vector<double> logn, logt;
  json raw = json::array();
  bool all_same = true;
  std::vector<std::string> labels;
  labels.reserve(v.size());
  for (const Variant& x : v) labels.push_back(x.label);
  for (const Size& size : sizes) {
    const int n = size.filled.result().N;
    const double ns = median(size.ns[0]);
    md << table_row(size, ref, v);
    all_same = all_same && size.same_at_all_counts;
    logn.push_back(std::log(static_cast<double>(n)));
    logt.push_back(std::log(ns * n));
    raw.push_back(row_json(o, size, labels));
  }
  // Least squares on log t = a + b log N.
  const double mx = mean(logn), my = mean(logt);
  double sxy = 0.0, sxx = 0.0;
  for (std::size_t k = 0; k < logn.size(); ++k)
    sxy += (logn[k] - mx) * (logt[k] - my), sxx += (logn[k] - mx) * (logn[k] - mx);
  const double exponent = sxx > 0 ? sxy / sxx : std::numeric_limits<double>::quiet_NaN();
  md << "\nCost of a step grows as **N^" << num(exponent, 3) << "** (" << v[0].label
     << ", least squares on log–log). Memory: the "
     << "resident memory the filled state added, per particle (an upper bound: the fill's freed "
     << "memory stays resident). Pairs within reach (touching, or apart within the cohesion "
     << "range) and touching: of the filled state when the gate opened.\n\n";
  publish(o, "scaling.md", md.str());
  if (!o.out.empty()) {
    write_plot(o, v, sizes, exponent);
    write_file(out_path(o, "scaling.json"),
               json{{"exponent", exponent}, {"steps", o.steps}, {"sizes", raw}}.dump(1) + "\n");
  }
  if (!all_same)
    std::fprintf(stderr,
                 "bench scaling: the state after a window depends on the thread count or kernel\n");
  return all_same ? 0 : 1;
}

}  // namespace

int run_scaling(const BenchOptions& o) {
  return scaling(o);
}

}  // namespace hopperflow::bench
