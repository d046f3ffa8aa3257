// The tables of table.hpp built from a sweep database: the matrices of the DEM's entries, the
// stress-arc prediction of every cell, the paper's values and the agreement with them.
#include "sweeps/table.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <numbers>
#include <tuple>

#include "arc/dem_mapping.hpp"
#include "common/format.hpp"
#include "common/input_error.hpp"
#include "sweeps/collapse.hpp"
#include "sweeps/protocol.hpp"

namespace hopperflow::sweeps {
namespace {

using nlohmann::json;

std::string fraction_text(double f) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "%.2f", f);
  return buf;
}

// The stress-arc prediction of a cell: "0" if it flows unvibrated, "flow" if vibration at h lets
// it flow, "arch" otherwise (docs/continuum.md, "Scaling to the DEM hopper").
ArcPrediction arc_prediction(const dem::Scene& s, const ArcSettings& a) {
  arc::DemHopperGeometry g;
  const double D = s.d_max;
  g.alpha = s.alpha;
  g.dim = s.dim;
  g.N = s.N;
  g.d_mean = s.d_mean / D;
  g.W = s.W / D;
  g.packing = a.packing.value_or(arc::default_packing(s.dim));
  g.R_vib = s.R_vib / D;
  g.A = s.A / D;
  arc::DemMaterial m;
  m.phi = std::atan(s.mu);
  m.phi_w = a.phi_w_deg ? *a.phi_w_deg * std::numbers::pi / 180.0 : std::atan(s.wall_friction());
  if (m.phi_w > m.phi)
    return ArcPrediction::not_applicable;  // the model needs phi_w <= phi (docs/continuum.md)
  m.rho_b = arc::bulk_density(s.rho, g.packing, s.dim);
  m.D = D;
  try {
    const double T = arc::calibrate_dem_T(g, m, a.B_crit);
    const arc::DemCellPrediction p = arc::predict_cell(g, m, T, s.B / D, s.h / D);
    return p.flows_still      ? ArcPrediction::flows_unvibrated
           : p.flows_vibrated ? ArcPrediction::flows_vibrated
                              : ArcPrediction::arches;
  } catch (const InputError&) {
    return ArcPrediction::none;
  }
}

template <class T>
std::size_t index_of(const std::vector<T>& v, const T& x) {
  for (std::size_t i = 0; i < v.size(); ++i)
    if (v[i] == x) return i;
  return v.size();
}

// The runs of a cell as the table counts them.
struct RunTally {
  double last_fraction = 0.0;  // grid: the discharged fraction of its run
  // probability: the runs that count (ended ok), the total ones among them, and the runs left out
  // (unstable or escaped); the discharged fractions of the counted runs summed.
  int counted = 0, total = 0, left_out = 0;
  double fraction_sum = 0.0;
  // The counted runs' times from t_vib to the first break (t10, 10 % discharged; 0 if before
  // t_vib), s, or to their end when they did not break (censored); all, and by frequency.
  std::vector<std::pair<double, bool>> breaks;
  std::map<double, std::vector<std::pair<double, bool>>> breaks_at;
};

std::map<int, RunTally> tally_runs(const Store& store, const std::map<int, const Cell*>& cells) {
  std::map<int, RunTally> tally;
  for (const StoredRun& r : store.runs()) {
    RunTally& t = tally[r.cell];
    t.last_fraction = r.fraction;
    if (r.status != dem::RunStatus::ok) {
      ++t.left_out;
      continue;
    }
    ++t.counted, t.total += r.flow == FlowClass::total ? 1 : 0;
    t.fraction_sum += r.fraction;
    if (const auto it = cells.find(r.cell); it != cells.end()) {
      t.breaks.push_back(first_break(r, it->second->scene));
      t.breaks_at[r.f].push_back(t.breaks.back());
    }
  }
  return tally;
}

// A probability cell's first break: the Kaplan-Meier median time from t_vib with its interval,
// and how many of its runs broke.
std::string break_text(const std::vector<std::pair<double, bool>>& breaks, double confidence) {
  if (breaks.empty()) return "";
  int broke = 0;
  for (const auto& [t, event] : breaks) broke += event ? 1 : 0;
  const std::string median = km_median_text(breaks, confidence);
  return median + (median == "\u2013" ? "; " : " s; ") + std::to_string(broke) + "/" +
         std::to_string(breaks.size()) + " broke";
}

// A statistical cell's first breaks: at f_max, and at every probed frequency ("0 Hz: –; 0/8
// broke · 40 Hz: 0.021 [0.015–0.030] s; 6/8 broke").
std::pair<std::string, std::string> statistical_break_text(const RunTally& runs, double f_max,
                                                           double confidence) {
  std::string at_max, all;
  for (const auto& [f, breaks] : runs.breaks_at) {
    const std::string text = format_number(f) + " Hz: " + break_text(breaks, confidence);
    if (f == f_max) at_max = text;
    all += (all.empty() ? "" : " \u00b7 ") + text;
  }
  return {at_max, all};
}

// What the table's cells are filled from: the sweep, its database and the records read from it.
struct Records {
  const SweepSpec& spec;
  const Store& store;
  std::map<int, StoredCell> cells;  // by cell index
  std::map<int, RunTally> runs;     // by cell index
  RunTally runs_of(int cell) const {
    const auto it = runs.find(cell);
    return it == runs.end() ? RunTally{} : it->second;
  }
};

// The tables' title, axes and settings, from the sweep; no matrix yet.
Tables tables_of(const SweepSpec& spec) {
  Tables t;
  t.name = spec.name;
  t.row_axis = spec.rows;
  t.grid = spec.mode == Mode::grid;
  t.column_axis = spec.columns;
  t.statistical = spec.mode == Mode::fcrit && spec.method == FcritMethod::statistical;
  t.settings = spec.statistical;
  t.probability = spec.mode == Mode::probability;
  t.probability_settings = spec.probability;
  t.f_max = spec.fcrit.f_max;
  t.arc_note = "stress-arc: T calibrated so the unvibrated critical outlet is " +
               value_key(json(spec.arc.B_crit)) +
               " D; 0 = flows unvibrated, flow = flows with the vibrator at h, arch = does not";
  return t;
}

// The keys of an axis's values (value_key), in file order.
std::vector<std::string> axis_keys(const SweepSpec& spec, const std::string& axis) {
  std::vector<std::string> keys;
  for (const Axis& a : spec.axes)
    if (a.name == axis)
      for (const json& v : a.values) keys.push_back(value_key(v));
  return keys;
}

// The matrix a cell belongs to: the values of its axes other than the rows and the columns.
std::string group_of(const Cell& cell, const SweepSpec& spec) {
  std::string group;
  for (const auto& [name, v] : cell.params.items())
    if (name != spec.rows && name != spec.columns)
      group += (group.empty() ? "" : ", ") + name + " = " + value_key(v);
  return group;
}

// A matrix with no cell in it yet.
Matrix blank_matrix(const std::string& group, const std::vector<std::string>& row_keys,
                    const std::vector<std::string>& col_keys) {
  Matrix m;
  m.group = group;
  m.rows = row_keys;
  m.columns = col_keys;
  const std::vector<std::string> blank(col_keys.size());
  m.dem = m.paper = m.onset = m.vibration = m.first_break = m.first_break_by_f =
      std::vector<std::vector<std::string>>(row_keys.size(), blank);
  m.arc.assign(row_keys.size(), std::vector<ArcPrediction>(col_keys.size(), ArcPrediction::none));
  m.kind.assign(row_keys.size(), std::vector<CellKind>(col_keys.size(), CellKind::none));
  m.stored.assign(row_keys.size(), std::vector<StoredCell>(col_keys.size()));
  m.cell_id.assign(row_keys.size(), std::vector<int>(col_keys.size(), -1));
  m.mean_p.assign(row_keys.size(), std::vector<double>(col_keys.size(), std::nan("")));
  m.p_total.assign(row_keys.size(), std::vector<BinomialEstimate>(col_keys.size()));
  return m;
}

// A probability cell's entry: P(total) [interval] k/n, the mean discharged fraction, and the runs
// left out.
std::string probability_text(const BinomialEstimate& e, const RunTally& runs) {
  const int k = runs.total, n = runs.counted;
  std::string text = n == 0 ? std::string("no run counts")
                            : fraction_text(e.p) + " [" + fraction_text(e.lo) + "\u2013" +
                                  fraction_text(e.hi) + "] " + std::to_string(k) + "/" +
                                  std::to_string(n) + "; fraction " +
                                  fraction_text(runs.fraction_sum / n);
  if (runs.left_out > 0) text += " (" + std::to_string(runs.left_out) + " left out)";
  return text;
}

// The DEM's entry of the cell at [r][c] and its kind: pending until settled (`settled` null),
// then its f_crit, its P(total) or its discharged fraction, as the mode has it.
void fill_dem(Matrix& m, std::size_t r, std::size_t c, const Cell& cell, const StoredCell* settled,
              const Records& rec, const Tables& t) {
  if (!settled) {
    m.dem[r][c] = "...";
    m.kind[r][c] = CellKind::pending;
  } else if (rec.spec.mode == Mode::fcrit) {
    m.dem[r][c] = settled->f_crit;
    m.kind[r][c] = settled->kind;
    m.stored[r][c] = *settled;
    if (t.statistical) {
      m.onset[r][c] = settled->onset;
      std::tie(m.first_break[r][c], m.first_break_by_f[r][c]) =
          statistical_break_text(rec.runs_of(cell.index), t.f_max, t.settings.confidence);
    }
  } else if (t.probability) {
    const RunTally runs = rec.runs_of(cell.index);
    const BinomialEstimate e =
        clopper_pearson(runs.total, runs.counted, rec.spec.probability.confidence);
    m.p_total[r][c] = e;
    m.mean_p[r][c] = e.p;
    m.kind[r][c] = CellKind::probability;
    m.dem[r][c] = probability_text(e, runs);
    m.first_break[r][c] = break_text(runs.breaks, rec.spec.probability.confidence);
  } else {
    m.dem[r][c] = fraction_text(rec.runs_of(cell.index).last_fraction);
    m.kind[r][c] = CellKind::grid;
  }
}

// The vibration of a cell's scene at f (Hz) over the whole window: Gamma, v and f (t_end - t_vib).
dem::VibrationMeasures vibration_at(const dem::Scene& s, double f) {
  dem::Scene at = s;
  at.f = std::max(0.0, f);
  return dem::vibration_measures(at, s.t_end);
}

std::string three(double v) {
  return format_number(v, 3);
}

// The cell's frequency as Gamma, v (mm/s) and cycles in the window: at f ("Γ 0.59; v 12.2 mm/s;
// 30 cycles"), with an interval [lo–hi], as a bracket lo–hi, or above f (an infinite cell).
enum class Span { point, interval, bracket, above };
std::string vibration_text(const dem::Scene& s, Span span, double f, double lo = 0.0,
                           double hi = 0.0) {
  if (!(s.vibrators && s.A > 0.0)) return "no vibrators";
  if (span == Span::point && !(f > 0.0)) return "unvibrated";
  const dem::VibrationMeasures m = vibration_at(s, f), l = vibration_at(s, lo),
                               h = vibration_at(s, hi);
  auto part = [&](const char* name, double dem::VibrationMeasures::*field, double scale,
                  const char* unit) {
    const std::string x = three(m.*field * scale), a = three(l.*field * scale),
                      b = three(h.*field * scale);
    const std::string value = span == Span::point      ? x
                              : span == Span::interval ? x + " [" + a + "\u2013" + b + "]"
                              : span == Span::bracket  ? a + "\u2013" + b
                                                       : "> " + x;
    return std::string(name) + value + unit;
  };
  return part("\u0393 ", &dem::VibrationMeasures::gamma, 1.0, "") + "; " +
         part("v ", &dem::VibrationMeasures::peak_speed, 1e3, " mm/s") + "; " +
         part("", &dem::VibrationMeasures::cycles, 1.0, " cycles");
}

// The vibration entry of a cell: at its frequency (grid, probability), or at its f_crit.
std::string cell_vibration(const Cell& cell, const StoredCell* settled, const Records& rec,
                           double f_max) {
  const dem::Scene& s = cell.scene;
  if (rec.spec.mode != Mode::fcrit) return vibration_text(s, Span::point, s.f);
  if (!settled) return "...";
  switch (settled->kind) {
    case CellKind::zero:
      return "unvibrated";
    case CellKind::infinite:
      return vibration_text(s, Span::above, f_max);
    case CellKind::estimate:
      if (settled->estimate && settled->ci_lo && settled->ci_hi)
        return vibration_text(s, Span::interval, *settled->estimate, *settled->ci_lo,
                              *settled->ci_hi);
      return "";
    case CellKind::bracket:
      if (settled->lo && settled->hi)
        return vibration_text(s, Span::bracket, 0.0, *settled->lo, *settled->hi);
      return "";
    default:
      return "";
  }
}

// The paper's value at row key `rk` and column key `ck`, or "".
std::string paper_value(const SweepSpec& spec, const std::string& rk, const std::string& ck) {
  const auto pr = spec.paper.find(rk);
  if (pr == spec.paper.end()) return "";
  const auto pc = pr->second.find(ck);
  return pc == pr->second.end() ? "" : pc->second;
}

// A bisection sweep whose only axis besides the rows and columns is "seed": the packings'
// bisections of every cell, and the paper's value placed among them; none for other sweeps.
std::optional<ProtocolMatrix> protocol_matrix(const SweepSpec& spec, const std::vector<Cell>& cells,
                                              const Records& rec,
                                              const std::vector<std::string>& row_keys,
                                              const std::vector<std::string>& col_keys, Tables& t) {
  if (spec.mode != Mode::fcrit || spec.method != FcritMethod::bisection) return std::nullopt;
  int seeds = 0;
  for (const Axis& a : spec.axes) {
    if (a.name == "seed")
      seeds = static_cast<int>(a.values.size());
    else if (a.name != spec.rows && a.name != spec.columns)
      return std::nullopt;
  }
  if (seeds < 2) return std::nullopt;
  ProtocolMatrix p;
  p.rows = row_keys, p.columns = col_keys, p.packings = seeds;
  const std::vector<std::string> blank(col_keys.size());
  p.ours = p.paper = p.comparison = std::vector<std::vector<std::string>>(row_keys.size(), blank);
  std::vector<std::vector<std::vector<BisectionDraw>>> draws(
      row_keys.size(), std::vector<std::vector<BisectionDraw>>(col_keys.size()));
  std::vector<std::vector<int>> pending(row_keys.size(), std::vector<int>(col_keys.size(), 0));
  for (const Cell& cell : cells) {
    const std::string rk = value_key(cell.params[spec.rows]),
                      ck = value_key(cell.params[spec.columns]);
    const std::size_t r = index_of(row_keys, rk), c = index_of(col_keys, ck);
    const auto it = rec.cells.find(cell.index);
    if (it == rec.cells.end() || !it->second.done) {
      ++pending[r][c];
      continue;
    }
    const StoredCell& s = it->second;
    if (s.kind == CellKind::zero) draws[r][c].push_back({BisectionDraw::zero, 0.0, 0.0});
    if (s.kind == CellKind::infinite)
      draws[r][c].push_back({BisectionDraw::infinite, t.f_max, t.f_max});
    if (s.kind == CellKind::bracket && s.lo && s.hi)
      draws[r][c].push_back({BisectionDraw::bracket, *s.lo, *s.hi});
  }
  for (std::size_t r = 0; r < row_keys.size(); ++r)
    for (std::size_t c = 0; c < col_keys.size(); ++c) {
      const std::vector<BisectionDraw>& d = draws[r][c];
      p.ours[r][c] = draws_text(d, t.f_max);
      if (pending[r][c] > 0) {
        if (!d.empty()) p.ours[r][c] += "; ";
        p.ours[r][c] += std::to_string(pending[r][c]) + " pending";
      }
      p.paper[r][c] = paper_value(spec, row_keys[r], col_keys[c]);
      const auto paper = read_paper_value(p.paper[r][c]);
      if (!paper || d.empty() || pending[r][c] > 0) continue;
      const PaperComparison cmp = compare_with_paper(d, *paper, t.f_max);
      p.comparison[r][c] = comparison_text(cmp);
      ++t.compared, t.agreed += cmp.agrees ? 1 : 0;
    }
  return p;
}

}  // namespace

std::pair<double, bool> first_break(const StoredRun& r, const dem::Scene& s) {
  if (r.t10) return {std::max(0.0, *r.t10 - s.t_vib), true};
  if (r.ended) return {std::max(0.0, *r.ended - s.t_vib), false};
  return {r.f > 0.0 ? r.cycles / r.f : s.t_end - s.t_vib, false};
}

std::map<double, SurvivalCurve> first_break_curves(const std::vector<StoredRun>& runs,
                                                   const dem::Scene& s, double confidence) {
  std::map<double, std::vector<std::pair<double, bool>>> by_f;
  for (const StoredRun& r : runs)
    if (r.status == dem::RunStatus::ok) by_f[r.f].push_back(first_break(r, s));
  std::map<double, SurvivalCurve> curves;
  for (const auto& [f, breaks] : by_f) curves[f] = kaplan_meier(breaks, confidence);
  return curves;
}

const char* to_string(ArcPrediction p) {
  switch (p) {
    case ArcPrediction::none:
      return "";
    case ArcPrediction::flows_unvibrated:
      return "0";
    case ArcPrediction::flows_vibrated:
      return "flow";
    case ArcPrediction::arches:
      return "arch";
    case ArcPrediction::not_applicable:
      return "n/a";
  }
  return "?";
}

Tables build_tables(const Store& store) {
  const json def = store.definition();
  if (def.is_null()) throw InputError("--db", "the database holds no sweep");
  const SweepSpec spec = sweep_from_json(def, "stored definition:", ".");
  const std::vector<Cell> cells = expand(spec);
  Tables t = tables_of(spec);
  const std::vector<std::string> row_keys = axis_keys(spec, spec.rows),
                                 col_keys = axis_keys(spec, spec.columns);
  Records rec{spec, store, {}, {}};
  for (StoredCell& c : store.cells()) rec.cells[c.cell] = c;
  std::map<int, const Cell*> by_index;
  for (const Cell& c : cells) by_index[c.index] = &c;
  rec.runs = tally_runs(store, by_index);
  std::map<std::string, std::size_t> groups;  // matrix of each group
  for (const Cell& cell : cells) {
    const std::string group = group_of(cell, spec);
    if (!groups.count(group)) {
      groups[group] = t.matrices.size();
      t.matrices.push_back(blank_matrix(group, row_keys, col_keys));
    }
    Matrix& m = t.matrices[groups[group]];
    const std::string rk = value_key(cell.params[spec.rows]),
                      ck = value_key(cell.params[spec.columns]);
    const std::size_t r = index_of(row_keys, rk), c = index_of(col_keys, ck);
    m.cell_id[r][c] = cell.index;
    const auto it = rec.cells.find(cell.index);
    const StoredCell* settled = it != rec.cells.end() && it->second.done ? &it->second : nullptr;
    fill_dem(m, r, c, cell, settled, rec, t);
    m.vibration[r][c] = cell_vibration(cell, settled, rec, t.f_max);
    m.arc[r][c] = arc_prediction(cell.scene, spec.arc);
    m.paper[r][c] = paper_value(spec, rk, ck);
  }
  t.protocol = protocol_matrix(spec, cells, rec, row_keys, col_keys, t);
  return t;
}

}  // namespace hopperflow::sweeps
