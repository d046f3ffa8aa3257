#include "sweeps/collapse_study.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numbers>
#include <set>
#include <sstream>

#include "common/format.hpp"
#include "common/input_error.hpp"
#include "render/line_plot.hpp"
#include "sweeps/statistical.hpp"
#include "sweeps/store.hpp"

namespace hopperflow::sweeps {
namespace {

using nlohmann::json;

// The cell key (B, h), D, of a cell's params.
std::pair<double, double> cell_key(const json& params, const dem::Scene& s, double D) {
  return {params.contains("B") ? params["B"].get<double>() : s.B / D,
          params.contains("h") ? params["h"].get<double>() : s.h / D};
}

}  // namespace

CollapseStudy read_collapse_study(const std::vector<std::string>& dbs) {
  if (dbs.empty()) throw InputError("--db", "give at least one database");
  CollapseStudy study;
  std::map<std::pair<double, double>, StudyCell> cells;
  std::set<int> versions;
  for (const std::string& db : dbs) {
    if (!std::filesystem::exists(db)) throw InputError("--db", "'" + db + "' does not exist");
    const Store store(db, true);
    const json def = store.definition();
    if (def.is_null()) throw InputError("--db", "'" + db + "' holds no sweep");
    const SweepSpec spec = sweep_from_json(def, db + ": stored definition:", ".");
    if (spec.mode != Mode::probability)
      throw InputError("--db", "'" + db + "' is not a probability sweep");
    study.sweeps.push_back(spec.name);
    versions.insert(physics_version_of(spec, store.hash()));
    study.D = spec.base_scene.value("d_max", study.D);
    const std::vector<Cell> expanded = expand(spec);
    std::map<int, const Cell*> by_index;
    for (const Cell& c : expanded) by_index[c.index] = &c;
    for (const StoredRun& r : store.runs()) {
      const auto it = by_index.find(r.cell);
      if (it == by_index.end()) continue;
      const dem::Scene& s = it->second->scene;
      const auto key = cell_key(it->second->params, s, study.D);
      StudyCell& cell = cells[key];
      cell.B = key.first;
      cell.h = key.second;
      if (r.status != dem::RunStatus::ok) {
        ++cell.left_out;
        continue;
      }
      const bool total = r.flow == FlowClass::total;
      if (!(r.f > 0.0)) {
        auto& [k, n] = cell.p0[s.A];
        k += total ? 1 : 0;
        ++n;
        continue;
      }
      dem::Scene at = s;
      at.f = r.f;
      const dem::VibrationMeasures m = dem::vibration_measures(at, s.t_end);
      StudyRun run;
      run.trial = {s.A, r.f, static_cast<int>(r.seed), total};
      run.gamma = m.gamma;
      run.speed = m.peak_speed;
      run.window = s.t_end - s.t_vib;
      run.cycles = m.cycles;
      if (total && r.t90) run.to_total = std::max(0.0, *r.t90 - s.t_vib);
      cell.runs.push_back(run);
    }
  }
  study.physics_version = versions.size() == 1 ? *versions.begin() : 0;
  for (auto& [key, cell] : cells) study.cells.push_back(std::move(cell));
  return study;
}

namespace {

// Groups a cell's runs by amplitude, then by a matched value of `x` (ln x rounded to 0.01, so
// values a rounding of the grid apart meet): (total, n) and the runs' times to total discharge.
struct Group {
  int k = 0, n = 0;
  double x = 0.0;  // the first run's value
  std::vector<std::pair<double, bool>> durations;
};
using Matched = std::map<long, std::map<double, Group>>;  // rounded ln x -> A -> group

template <class X>
Matched matched(const StudyCell& cell, X x) {
  // Values within 1 % of the one before them in increasing order share a key.
  std::vector<double> values;
  for (const StudyRun& r : cell.runs) values.push_back(std::log(x(r)));
  std::sort(values.begin(), values.end());
  std::map<double, long> key_of;
  long next = 0;
  for (std::size_t i = 0; i < values.size(); ++i)
    key_of[values[i]] = i > 0 && values[i] - values[i - 1] < 0.01 ? next - 1 : next++;
  Matched m;
  for (const StudyRun& r : cell.runs) {
    const long key = key_of.at(std::log(x(r)));
    Group& g = m[key][r.trial.A];
    if (g.n == 0) g.x = x(r);
    g.k += r.trial.total ? 1 : 0;
    ++g.n;
    g.durations.push_back(r.to_total ? std::pair{*r.to_total, true} : std::pair{r.window, false});
  }
  return m;
}

std::vector<double> amplitudes(const CollapseStudy& study) {
  std::set<double> a;
  for (const StudyCell& c : study.cells)
    for (const StudyRun& r : c.runs) a.insert(r.trial.A);
  return {a.begin(), a.end()};
}

std::vector<Trial> trials_of(const StudyCell& c) {
  std::vector<Trial> t;
  for (const StudyRun& r : c.runs) t.push_back(r.trial);
  return t;
}

void score_table(std::ostringstream& md, const CollapseStudy& study) {
  const std::vector<CollapseVariable> vars = collapse_variables();
  md << "#### Which variable P(total) follows\n\n"
     << "Held-out log loss of one non-decreasing curve P(total | x) for all amplitudes, minus "
        "that of a curve of f for each amplitude apart, in nats per run (leave one seed out; ± "
        "one standard error over the seeds). Near 0: x carries all that A and f say; above: the "
        "amplitudes do not meet on x. The lowest of each row in bold.\n\n"
     << "| B, h (D) | runs |";
  for (const CollapseVariable& v : vars) md << " " << v.name << " |";
  md << "\n|---|---|";
  for (std::size_t k = 0; k < vars.size(); ++k) md << "---|";
  md << "\n";
  std::vector<double> sum(vars.size(), 0.0), var(vars.size(), 0.0);
  int runs = 0;
  for (const StudyCell& c : study.cells) {
    const std::vector<Trial> t = trials_of(c);
    std::vector<CollapseScore> s;
    s.reserve(vars.size());
    for (const CollapseVariable& v : vars) s.push_back(cross_validated(t, v));
    std::size_t best = 0;
    for (std::size_t k = 1; k < s.size(); ++k)
      if (s[k].delta < s[best].delta) best = k;
    md << "| " << format_number(c.B) << ", " << format_number(c.h) << " | " << t.size() << " |";
    for (std::size_t k = 0; k < s.size(); ++k) {
      const std::string cell = fixed(s[k].delta, 3) + " ± " + fixed(s[k].delta_se, 3);
      md << " " << (k == best ? "**" + cell + "**" : cell) << " |";
      sum[k] += s[k].delta * s[k].trials;
      var[k] += std::pow(s[k].delta_se * s[k].trials, 2);
    }
    runs += static_cast<int>(t.size());
    md << "\n";
  }
  md << "| all | " << runs << " |";
  for (std::size_t k = 0; k < vars.size(); ++k)
    md << " " << fixed(sum[k] / std::max(runs, 1), 3) << " ± "
       << fixed(std::sqrt(var[k]) / std::max(runs, 1), 3) << " |";
  md << "\n\n";
}

void exponent_table(std::ostringstream& md, const CollapseStudy& study) {
  md << "#### The exponent\n\n"
     << "x = ln A + β ln(2πf): β = 0 is the displacement, 1 the surface speed, 2 the intensity "
        "Γ; f alone is β → ∞. The held-out loss against the reference as above, nats per run, "
        "each cell fitted apart; the lowest of each row in bold.\n\n| B, h (D) |";
  std::vector<double> betas;
  for (int k = 0; k <= 16; ++k) betas.push_back(0.25 * k);
  for (double b : betas) md << " " << format_number(b) << " |";
  md << " f alone |\n|---|";
  for (std::size_t k = 0; k <= betas.size(); ++k) md << "---|";
  md << "\n";
  int runs = 0;
  std::vector<double> sum(betas.size() + 1, 0.0), var(betas.size() + 1, 0.0);
  auto row = [&](const std::string& name, const std::vector<double>& loss) {
    const std::size_t best =
        static_cast<std::size_t>(std::min_element(loss.begin(), loss.end()) - loss.begin());
    md << "| " << name << " |";
    for (std::size_t k = 0; k < loss.size(); ++k)
      md << " " << (k == best ? "**" + fixed(loss[k], 3) + "**" : fixed(loss[k], 3)) << " |";
    md << "\n";
  };
  for (const StudyCell& c : study.cells) {
    const std::vector<Trial> t = trials_of(c);
    std::vector<CollapseScore> score;
    score.reserve(betas.size() + 1);
    for (double b : betas) score.push_back(cross_validated(t, CollapseVariable{"", 1.0, b}));
    score.push_back(cross_validated(t, CollapseVariable{"", 0.0, 1.0}));
    std::vector<double> loss;
    for (std::size_t k = 0; k < score.size(); ++k) {
      loss.push_back(score[k].delta);
      sum[k] += score[k].delta * t.size();
      var[k] += std::pow(score[k].delta_se * t.size(), 2);
    }
    runs += static_cast<int>(t.size());
    row(format_number(c.B) + ", " + format_number(c.h), loss);
  }
  for (double& v : sum) v /= std::max(runs, 1);
  row("all", sum);
  md << "| ± (all) |";
  for (double v : var) md << " " << fixed(std::sqrt(v) / std::max(runs, 1), 3) << " |";
  md << "\n\nThe loss depends on β only through the order of the runs on x, which changes where "
        "two "
        "amplitudes' grid points swap: at β = 2/k and 4/k (k = 1, 2, ...), so β is resolved to "
        "those intervals.\n\n";
}

void matched_tables(std::ostringstream& md, const CollapseStudy& study) {
  const std::vector<double> as = amplitudes(study);
  auto table = [&](const StudyCell& c, const char* name, const char* unit, auto x, int digits) {
    md << "| " << name << unit << " |";
    for (double a : as) md << " A = " << format_number(a / study.D) << " D |";
    md << "\n|---|";
    for (std::size_t k = 0; k < as.size(); ++k) md << "---|";
    md << "\n";
    for (const auto& [key, by_a] : matched(c, x)) {
      md << "| " << fixed(by_a.begin()->second.x, digits) << " |";
      for (double a : as) {
        const auto g = by_a.find(a);
        if (g == by_a.end()) {
          md << " |";
          continue;
        }
        md << " " << g->second.k << "/" << g->second.n << "; "
           << km_median_text(g->second.durations) << " |";
      }
      md << "\n";
    }
    md << "\n";
  };
  md << "#### P(total) and the time to discharge at matched values\n\n"
     << "Each entry: total runs / runs (16 seeds); then the Kaplan–Meier median of t90 − t_vib "
        "in s with its 90 % interval (runs not total by t_end censored there; – no median: "
        "fewer than half discharged; … the interval's upper end beyond the run).\n\n";
  for (const StudyCell& c : study.cells) {
    md << "**B = " << format_number(c.B) << " D, h = " << format_number(c.h)
       << " D.** Unvibrated (vibrators at rest, protruding A):";
    for (const auto& [a, kn] : c.p0)
      md << " A = " << format_number(a / study.D) << " D " << kn.first << "/" << kn.second << ";";
    if (c.left_out > 0)
      md << " " << c.left_out << (c.left_out == 1 ? " run" : " runs")
         << " unstable or escaped, left out;";
    md << "\n\n";
    table(
        c, "Γ", "", [](const StudyRun& r) { return r.gamma; }, 3);
    table(
        c, "v", " (mm/s)", [](const StudyRun& r) { return 1e3 * r.speed; }, 2);
  }
}

}  // namespace

std::string collapse_markdown(const CollapseStudy& study) {
  std::ostringstream md;
  md << "### The collapse study: which vibration variable breaks the arch\n\n"
     << "Databases:";
  for (const std::string& s : study.sweeps) md << " " << s << ";";
  md << " physics version "
     << (study.physics_version > 0 ? std::to_string(study.physics_version) : "mixed") << ".\n\n";
  score_table(md, study);
  exponent_table(md, study);
  matched_tables(md, study);
  return md.str();
}

namespace {

// P(total) against x for each amplitude: the points, joined, and the 90 % Clopper-Pearson band
// as dashed lines of the same colour.
void p_plot(const CollapseStudy& study, const StudyCell& c, const std::string& what,
            const std::string& x_label, double (*x)(const StudyRun&), const std::string& path) {
  render::LinePlot plot;
  plot.title = "B = " + format_number(c.B) + " D, h = " + format_number(c.h) +
               " D: P(total) against " + what;
  plot.x_label = x_label;
  plot.y_label = "P(total), 90 % band";
  const std::vector<double> as = amplitudes(study);
  for (std::size_t i = 0; i < as.size(); ++i) {
    std::map<double, std::pair<int, int>> at;
    for (const StudyRun& r : c.runs)
      if (r.trial.A == as[i]) {
        auto& [k, n] = at[x(r)];
        k += r.trial.total ? 1 : 0;
        ++n;
      }
    render::Series mid, lo, hi;
    mid.label = "A = " + format_number(as[i] / study.D) + " D";
    mid.rgb = lo.rgb = hi.rgb = render::palette(i);
    lo.dashed = hi.dashed = true;
    for (const auto& [xv, kn] : at) {
      const BinomialEstimate e = clopper_pearson(kn.first, kn.second, 0.9);
      mid.x.push_back(xv);
      mid.y.push_back(e.p);
      lo.x.push_back(xv);
      lo.y.push_back(e.lo);
      hi.x.push_back(xv);
      hi.y.push_back(e.hi);
    }
    plot.series.push_back(mid);
    plot.series.push_back(lo);
    plot.series.push_back(hi);
  }
  render::write_png(plot, path);
}

}  // namespace

void collapse_figures(const CollapseStudy& study, const std::string& figures) {
  if (figures.empty()) return;
  std::filesystem::create_directories(figures);
  for (const StudyCell& c : study.cells) {
    const std::string stem = figures + "/B" + format_number(c.B) + "-h" + format_number(c.h);
    p_plot(
        study, c, "Gamma", "log10 Gamma, Gamma = A (2 pi f)^2 / g",
        [](const StudyRun& r) { return std::log10(r.gamma); }, stem + "-gamma.png");
    p_plot(
        study, c, "v", "log10 (v / (mm/s)), v = 2 pi A f",
        [](const StudyRun& r) { return std::log10(1e3 * r.speed); }, stem + "-v.png");
    p_plot(
        study, c, "cycles", "log10 cycles in the window, f (t_end - t_vib)",
        [](const StudyRun& r) { return std::log10(r.cycles); }, stem + "-cycles.png");
  }
  // The held-out loss against the exponent, a line per cell.
  render::LinePlot plot;
  plot.title = "Held-out loss of one curve in ln A + beta ln(2 pi f), against a curve per A";
  plot.x_label = "beta (0: displacement, 1: surface speed v, 2: Gamma)";
  plot.y_label = "extra held-out log loss, nats per run";
  for (std::size_t i = 0; i < study.cells.size(); ++i) {
    const StudyCell& c = study.cells[i];
    const std::vector<Trial> t = trials_of(c);
    render::Series s;
    s.label = "B " + format_number(c.B) + ", h " + format_number(c.h);
    s.rgb = render::palette(i);
    for (int k = 0; k <= 16; ++k) {
      s.x.push_back(0.25 * k);
      s.y.push_back(cross_validated(t, CollapseVariable{"", 1.0, 0.25 * k}).delta);
    }
    plot.series.push_back(s);
  }
  render::write_png(plot, figures + "/beta.png");
}

}  // namespace hopperflow::sweeps
