// bench footprint: what a pair costs for the size of the bed alone. One settled 3D bed is filled
// once; then copies of it are laid side by side, far enough apart that no pair joins two copies,
// so that every copy keeps the bed's pairs and their order in memory and only the memory a step
// goes through grows. The pair pass of each copy count is timed with each pair kernel, all
// taking turns, and its final positions compared between kernels. With an eviction buffer, each
// is timed again with the buffer swept before every step, outside the pair pass's clock, so that
// each step starts with the bed's data out of the caches.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <numeric>
#include <random>
#include <sstream>
#include <thread>

#include "common/files.hpp"
#include "common/format.hpp"
#include "dem/hopper.hpp"
#include "dem/pair_lanes.hpp"
#include "lab/lab.hpp"
#include "lab/shared.hpp"

namespace hopperflow::bench {
namespace {

using nlohmann::json;

// The bed by default: the 2x10^4-particle bed of docs/performance.md, heap-filled, at rest.
const std::vector<std::string> kDefaultSets = {"N=20000", "W=10", "fill_placement=heap",
                                               "t_open=0.2", "f=0"};
constexpr double kGapD = 20.0;  // between copies, in particle diameters

struct Sample {
  double ns_per_pair = 0.0;            // pair pass, per pair within reach
  double entries = 0.0, within = 0.0;  // per particle
  std::vector<double> x;               // final positions
};

// Reads and writes one double of every cache line of `buffer`, so that the lines it held before
// have left the caches.
double sweep(std::vector<double>& buffer) {
  double sum = 0.0;
  for (std::size_t k = 0; k < buffer.size(); k += 8) sum += (buffer[k] += 1.0);
  return sum;
}

// `copies` copies of `bed` side by side along x, without walls or gravity, stepped `steps`
// times on one thread with `kernel`, the pair pass timed by the phase clock; `evict`, when not
// empty, swept before every step.
Sample time_copies(const dem::Particles<3>& bed, int last_id, const dem::SystemSettings& set,
                   double shift, int copies, long steps, double dt, dem::PairKernel kernel,
                   std::vector<double>& evict) {
  dem::set_pair_kernel(kernel);
  dem::System<3> sys(set);
  for (int c = 0; c < copies; ++c) {
    dem::Particles<3> copy = bed;
    for (std::size_t i = 0; i < copy.size(); ++i) {
      copy.x[i][0] += c * shift;
      copy.id[i] += c * (last_id + 1);  // ids unique over the copies (the fill left gaps)
    }
    sys.add_particles(copy);
  }
  sys.step(dt);  // the lists built outside the timed steps
  sys.set_profiling(true);
  volatile double swept = 0.0;  // kept, so that the sweep is not optimised away
  for (long s = 0; s < steps; ++s) {
    if (!evict.empty()) swept = swept + sweep(evict);
    sys.step(dt);
  }
  const dem::PhaseTimes& t = sys.phase_times();
  const auto counts = sys.pair_counts();
  const double n = static_cast<double>(sys.particles().size());
  Sample out;
  out.ns_per_pair = t.pairs / t.particle_steps * 1e9 * n / std::max(1.0, double(counts.within));
  out.entries = t.pair_entries / t.particle_steps;
  out.within = static_cast<double>(counts.within) / n;
  for (const auto& x : sys.particles().x) out.x.insert(out.x.end(), {x[0], x[1], x[2]});
  return out;
}

// The kernels asked for, each once, in the order given; each is set once here, so that one this
// processor lacks is refused before the fill.
std::vector<dem::PairKernel> kernels_of(const BenchOptions& o) {
  std::vector<dem::PairKernel> k;
  for (dem::PairKernel kernel : kernels_asked(o))
    if (std::find(k.begin(), k.end(), kernel) == k.end()) k.push_back(kernel);
  const dem::PairKernel as_run = dem::pair_kernel();
  for (dem::PairKernel kernel : k) dem::set_pair_kernel(kernel);
  dem::set_pair_kernel(as_run);
  return k;
}

// A timed column: a kernel, with the caches as the steps leave them or evicted before each step.
struct Column {
  dem::PairKernel kernel;
  bool evicted;
  std::size_t as_is;  // the column of this kernel without eviction
  std::string name() const {
    return std::string(dem::pair_kernel_name(kernel)) + (evicted ? "_evicted" : "");
  }
};

// Each kernel as is, then (with an eviction buffer) each kernel evicted.
std::vector<Column> columns_of(const std::vector<dem::PairKernel>& kernels, bool evict) {
  std::vector<Column> c;
  c.reserve(2 * kernels.size());
  for (std::size_t k = 0; k < kernels.size(); ++k) c.push_back({kernels[k], false, k});
  if (evict)
    for (std::size_t k = 0; k < kernels.size(); ++k) c.push_back({kernels[k], true, k});
  return c;
}

// The bytes a step goes through a particle: the seven arrays of 3-vectors it reads or writes
// (positions, half-step and predicted velocities, spins, forces, torques, positions at the last
// rebuild), the three of doubles (radii, inverse masses and inertias), and the pair records.
double step_bytes_per_particle(double entries) {
  return 7.0 * sizeof(dem::Vec<3>) + 3.0 * sizeof(double) +
         entries * static_cast<double>(sizeof(dem::Pair<3>));
}

// The machine's load latency for data of one size: one dependent load at a time over a buffer's
// cache lines in random order, a single cycle through all of them (Sattolo's shuffle), after one
// lap that warms the buffer and counts the lines the cycle visits.
struct Latency {
  double mb = 0.0, ns = 0.0;
  std::size_t lines = 0, cycle = 0;  // the buffer's lines, and those one lap visits
};
Latency load_latency(double mb) {
  struct alignas(64) Line {
    std::size_t next;
  };
  Latency out;
  out.mb = mb;
  out.lines = static_cast<std::size_t>(mb * 1048576.0) / sizeof(Line);
  std::vector<std::size_t> order(out.lines);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::mt19937_64 rng(1);
  for (std::size_t k = out.lines - 1; k > 0; --k)
    std::swap(order[k], order[std::uniform_int_distribution<std::size_t>(0, k - 1)(rng)]);
  std::vector<Line> buffer(out.lines);
  for (std::size_t k = 0; k < out.lines; ++k) buffer[k].next = order[k];
  std::size_t q = 0;
  do {
    q = buffer[q].next;
    ++out.cycle;
  } while (q != 0 && out.cycle <= out.lines);
  const std::size_t hops = std::max<std::size_t>(2000000, 2 * out.lines);
  const auto start = std::chrono::steady_clock::now();
  for (std::size_t h = 0; h < hops; ++h) q = buffer[q].next;
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  volatile std::size_t kept = q;  // the chase is not optimised away
  static_cast<void>(kept);
  out.ns = seconds / static_cast<double>(hops) * 1e9;
  return out;
}

// The latencies as a table, for footprint.md.
std::string latency_table(const std::vector<Latency>& latencies) {
  std::ostringstream md;
  md << "\n### The machine's load latency\n\nOne dependent load at a time over a buffer's "
     << "cache lines in random order (one cycle through all of them), after a lap that warms it: "
     << "where the caches end, against the memory a step of each copy count goes through.\n\n"
     << "| buffer, MB | ns a load |\n|---|---|\n";
  for (const Latency& l : latencies) md << "| " << num(l.mb, 3) << " | " << num(l.ns, 3) << " |\n";
  return md.str();
}

// samples[copy count][column]: the rounds' samples.
using Samples = std::vector<std::vector<std::vector<Sample>>>;

// The header of the table in DIR/footprint.md.
std::string table_head(const BenchOptions& o, std::size_t per_copy,
                       const std::vector<Column>& columns) {
  std::ostringstream md;
  md << "## A pair's cost against the bed's footprint (`hopperflow bench footprint`)\n\n"
     << "One bed of " << per_copy << " particles (paper-3d with";
  for (const std::string& s : kDefaultSets) md << " " << s;
  if (!o.sets.empty()) md << ", then";
  for (const std::string& s : o.sets) md << " " << s;
  md << "), copied side by side " << fixed(kGapD, 0) << " D apart, no walls, no gravity; the pair "
     << "pass over " << o.steps << " steps on one thread, per pair within reach; medians of "
     << o.repeat << ", copy counts and columns taking turns.";
  if (o.evict_mb > 0)
    md << " \"Evicted\": a buffer of " << o.evict_mb << " MB read and written before every "
       << "step, outside the pair pass's clock, so that each step starts with the bed's data out "
       << "of the caches; \"against as is\": against the same kernel and copy count without it.";
  md << "\n\n| copies | N | entries / within reach, per particle | a step's data, MB |";
  for (const Column& c : columns)
    md << " " << dem::pair_kernel_name(c.kernel) << (c.evicted ? " evicted" : "")
       << ", ns / pair | against " << (c.evicted ? "as is" : "1 copy") << " |";
  md << "\n|---|---|---|---|";
  for (std::size_t k = 0; k < columns.size(); ++k) md << "---|---|";
  md << "\n";
  return md.str();
}

// The table (stdout, and DIR/footprint.md) and the raw numbers (DIR/footprint.json).
void publish_tables(const BenchOptions& o, std::size_t per_copy,
                    const std::vector<Latency>& latencies, const std::vector<Column>& columns,
                    const Samples& samples, bool same) {
  std::ostringstream md;
  md << table_head(o, per_copy, columns);
  json raw = {{"particles_per_copy", per_copy},
              {"steps", o.steps},
              {"evict_mb", o.evict_mb},
              {"rows", json::array()}};
  std::vector<double> base(columns.size(), 0.0);
  for (std::size_t c = 0; c < o.copies.size(); ++c) {
    const Sample& first = samples[c][0].front();
    md << "| " << o.copies[c] << " | " << o.copies[c] * static_cast<long>(per_copy) << " | "
       << fixed(first.entries, 2) << " / " << fixed(first.within, 2) << " |";
    const double step_mb = static_cast<double>(o.copies[c]) * static_cast<double>(per_copy) *
                           step_bytes_per_particle(first.entries) / 1048576.0;
    md << " " << fixed(step_mb, 1) << " |";
    json row = {{"copies", o.copies[c]},
                {"step_data_mb", step_mb},
                {"entries_per_particle", first.entries},
                {"within_reach_per_particle", first.within}};
    std::vector<double> medians;
    for (std::size_t k = 0; k < columns.size(); ++k) {
      std::vector<double> v;
      for (const Sample& s : samples[c][k]) v.push_back(s.ns_per_pair);
      const double m = median(v);
      medians.push_back(m);
      if (c == 0) base[k] = m;
      const double against = columns[k].evicted ? medians[columns[k].as_is] : base[k];
      const auto [mn, mx] = std::minmax_element(v.begin(), v.end());
      md << " " << num(m, 2) << " (" << num(*mn, 2) << "–" << num(*mx, 2) << ") | "
         << num(m / against, 2) << " |";
      row[columns[k].name()] = v;
    }
    md << "\n";
    raw["rows"].push_back(row);
  }
  if (o.copies.front() != 1) md << "\n(\"against 1 copy\": against the first copy count given.)\n";
  if (columns.size() > 1)
    md << "\nFinal positions the same to the bit in every column: " << (same ? "yes" : "**no**")
       << ".\n";
  raw["same_in_every_column"] = same;
  md << latency_table(latencies);
  raw["load_latency"] = json::array();
  for (const Latency& l : latencies)
    raw["load_latency"].push_back(
        {{"mb", l.mb}, {"ns", l.ns}, {"lines", l.lines}, {"lines_one_lap_visits", l.cycle}});
  publish(o, "footprint.md", md.str());
  if (!o.out.empty()) write_file(out_path(o, "footprint.json"), raw.dump(1) + "\n");
}

}  // namespace

int run_footprint(const BenchOptions& o) {
  prepare_out(o);
  std::vector<std::string> sets = kDefaultSets;
  sets.insert(sets.end(), o.sets.begin(), o.sets.end());
  const dem::Scene scene = load(o, "paper-3d", sets);
  const dem::PairKernel as_run = dem::pair_kernel();
  const std::vector<dem::PairKernel> kernels = kernels_of(o);
  dem::HopperRun<3> filled(scene);
  filled.set_threads(static_cast<int>(std::max(1u, std::thread::hardware_concurrency())));
  std::fprintf(stderr, "bench footprint: %d particles, filling to t_open = %g s\n", scene.N,
               scene.t_open);
  filled.advance_to(scene.t_open);
  const dem::Particles<3>& bed = filled.system().particles();
  double lo = 0.0, hi = 0.0;
  int last_id = 0;
  for (std::size_t i = 0; i < bed.size(); ++i) {
    lo = i ? std::min(lo, bed.x[i][0]) : bed.x[i][0];
    hi = i ? std::max(hi, bed.x[i][0]) : bed.x[i][0];
    last_id = std::max(last_id, bed.id[i]);
  }
  const double shift = hi - lo + kGapD * scene.d_max;
  dem::SystemSettings set = dem::system_settings(scene);
  set.g = 0.0;  // a bed falling as a whole would rebuild its lists for nothing
  const std::vector<Column> columns = columns_of(kernels, o.evict_mb > 0);
  std::vector<double> evict(static_cast<std::size_t>(o.evict_mb) << 17, 0.0);  // 2^17 doubles a MB
  std::vector<double> none;
  Samples samples(o.copies.size(), std::vector<std::vector<Sample>>(columns.size()));
  bool same = true;
  for (int r = 0; r < o.repeat; ++r)
    for (std::size_t c = 0; c < o.copies.size(); ++c)
      for (std::size_t k = 0; k < columns.size(); ++k) {
        Sample s = time_copies(bed, last_id, set, shift, o.copies[c], o.steps, scene.dt,
                               columns[k].kernel, columns[k].evicted ? evict : none);
        if (k > 0) same = same && s.x == samples[c][0].back().x;
        samples[c][k].push_back(std::move(s));
      }
  dem::set_pair_kernel(as_run);

  std::vector<Latency> latencies;
  bool cycles = true;  // every lap through every line once
  for (double mb : {0.25, 1.0, 4.0, 16.0, 32.0, 64.0}) {
    latencies.push_back(load_latency(mb));
    cycles = cycles && latencies.back().cycle == latencies.back().lines;
  }
  publish_tables(o, bed.size(), latencies, columns, samples, same);
  if (!cycles) std::fprintf(stderr, "bench footprint: a latency chase missed lines\n");
  if (!same) std::fprintf(stderr, "bench footprint: the columns' final positions differ\n");
  return same && cycles ? 0 : 1;
}

}  // namespace hopperflow::bench
