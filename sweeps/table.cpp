#include "sweeps/table.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <numbers>
#include <optional>
#include <sstream>

#include "arc/dem_mapping.hpp"
#include "common/format.hpp"
#include "common/input_error.hpp"
#include "io/scene_json.hpp"
#include "render/heatmap.hpp"
#include "render/line_plot.hpp"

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

// The mean of the fitted P(total | f) over [0, f_max] (trapezoids), NaN without a curve.
double mean_probability(const std::vector<FitPoint>& curve, double f_max) {
  if (curve.size() < 2 || !(f_max > 0.0)) return std::nan("");
  double area = 0.0;
  for (std::size_t i = 1; i < curve.size(); ++i)
    area += 0.5 * (curve[i].p + curve[i - 1].p) * (curve[i].f - curve[i - 1].f);
  return area / (curve.back().f - curve.front().f);
}

template <class T>
std::size_t index_of(const std::vector<T>& v, const T& x) {
  for (std::size_t i = 0; i < v.size(); ++i)
    if (v[i] == x) return i;
  return v.size();
}

// Whether the paper's value of a cell agrees with a statistical cell (SPEC section 5): a bracket
// "lo–hi" when it overlaps our f_crit interval, "0" when our interval reaches 0, "∞(F)" when it
// reaches past F. "yes" | "no" | "" (no paper value, or not a value this rule reads).
std::string agreement(const std::string& paper, const StoredCell& ours) {
  if (paper.empty() || !ours.ci_lo || !ours.ci_hi) return "";
  const double lo = *ours.ci_lo, hi = *ours.ci_hi;
  if (paper == "0") return lo <= 0.0 ? "yes" : "no";
  const std::string inf = "\u221e(";
  if (paper.rfind(inf, 0) == 0) return hi >= std::atof(paper.c_str() + inf.size()) ? "yes" : "no";
  const std::size_t dash = paper.find("\u2013");
  if (dash == std::string::npos) return "";
  const double p_lo = std::atof(paper.c_str()), p_hi = std::atof(paper.c_str() + dash + 3);
  return lo <= p_hi && hi >= p_lo ? "yes" : "no";
}

}  // namespace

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
  std::vector<std::string> row_keys, col_keys;
  for (const Axis& a : spec.axes) {
    if (a.name == spec.rows)
      for (const json& v : a.values) row_keys.push_back(value_key(v));
    if (a.name == spec.columns)
      for (const json& v : a.values) col_keys.push_back(value_key(v));
  }
  std::map<int, StoredCell> stored;
  for (StoredCell& c : store.cells()) stored[c.cell] = c;
  std::map<int, double> grid_fraction;
  std::map<int, std::array<int, 3>> tally;  // probability: total, counted, left out
  std::map<int, double> fraction_sum;       // probability: over the counted runs
  for (const StoredRun& r : store.runs()) {
    grid_fraction[r.cell] = r.fraction;
    auto& [k, n, out] = tally[r.cell];
    if (r.status != dem::RunStatus::ok) {
      ++out;
      continue;
    }
    ++n, k += r.flow == "total" ? 1 : 0;
    fraction_sum[r.cell] += r.fraction;
  }
  std::map<std::string, std::size_t> groups;
  for (const Cell& cell : cells) {
    std::string group;
    for (const auto& [name, v] : cell.params.items())
      if (name != spec.rows && name != spec.columns)
        group += (group.empty() ? "" : ", ") + name + " = " + value_key(v);
    if (!groups.count(group)) {
      groups[group] = t.matrices.size();
      Matrix m;
      m.group = group;
      m.rows = row_keys;
      m.columns = col_keys;
      const std::vector<std::string> blank(col_keys.size());
      m.dem = m.paper = m.agree = std::vector<std::vector<std::string>>(row_keys.size(), blank);
      m.arc.assign(row_keys.size(),
                   std::vector<ArcPrediction>(col_keys.size(), ArcPrediction::none));
      m.kind.assign(row_keys.size(), std::vector<CellKind>(col_keys.size(), CellKind::none));
      m.stored.assign(row_keys.size(), std::vector<StoredCell>(col_keys.size()));
      m.cell_id.assign(row_keys.size(), std::vector<int>(col_keys.size(), -1));
      m.mean_p.assign(row_keys.size(), std::vector<double>(col_keys.size(), std::nan("")));
      m.p_total.assign(row_keys.size(), std::vector<BinomialEstimate>(col_keys.size()));
      t.matrices.push_back(std::move(m));
    }
    Matrix& m = t.matrices[groups[group]];
    const std::string rk = value_key(cell.params[spec.rows]),
                      ck = value_key(cell.params[spec.columns]);
    const std::size_t r = index_of(row_keys, rk), c = index_of(col_keys, ck);
    m.cell_id[r][c] = cell.index;
    const auto it = stored.find(cell.index);
    const bool done = it != stored.end() && it->second.done;
    if (!done) {
      m.dem[r][c] = "...";
      m.kind[r][c] = CellKind::pending;
    } else if (spec.mode == Mode::fcrit) {
      m.dem[r][c] = it->second.f_crit;
      m.kind[r][c] = it->second.kind;
      m.stored[r][c] = it->second;
      if (t.statistical) m.mean_p[r][c] = mean_probability(store.fit_curve(cell.index), t.f_max);
    } else if (t.probability) {
      const auto [k, n, out] = tally[cell.index];
      const BinomialEstimate e = clopper_pearson(k, n, spec.probability.confidence);
      m.p_total[r][c] = e;
      m.mean_p[r][c] = e.p;
      m.kind[r][c] = CellKind::probability;
      m.dem[r][c] = n == 0 ? std::string("no run counts")
                           : fraction_text(e.p) + " [" + fraction_text(e.lo) + "\u2013" +
                                 fraction_text(e.hi) + "] " + std::to_string(k) + "/" +
                                 std::to_string(n) + "; fraction " +
                                 fraction_text(fraction_sum[cell.index] / n);
      if (out > 0) m.dem[r][c] += " (" + std::to_string(out) + " left out)";
    } else {
      m.dem[r][c] = fraction_text(grid_fraction[cell.index]);
      m.kind[r][c] = CellKind::grid;
    }
    m.arc[r][c] = arc_prediction(cell.scene, spec.arc);
    const auto pr = spec.paper.find(rk);
    if (pr != spec.paper.end()) {
      const auto pc = pr->second.find(ck);
      if (pc != pr->second.end()) m.paper[r][c] = pc->second;
    }
    if (t.statistical && done) {
      m.agree[r][c] = agreement(m.paper[r][c], it->second);
      if (!m.agree[r][c].empty()) ++t.compared, t.agreed += m.agree[r][c] == "yes" ? 1 : 0;
    }
  }
  return t;
}

namespace {

// An axis as a label: with " (D)" when it is a length given in D.
std::string axis_label(const std::string& axis) {
  return io::is_length_in_D(axis) ? axis + " (D)" : axis;
}

void md_matrix(std::ostringstream& o, const Tables& t, const Matrix& m,
               const std::vector<std::vector<std::string>>& cells, const std::string& title) {
  // Lengths are in D: one "(D)" for a pair of lengths, else on the axis that is one.
  const bool both = io::is_length_in_D(t.row_axis) && io::is_length_in_D(t.column_axis);
  o << "**" << title << "**\n\n| " << (both ? t.row_axis : axis_label(t.row_axis)) << " \\ "
    << axis_label(t.column_axis) << " |";
  for (const std::string& c : m.columns) o << " " << c << " |";
  o << "\n|---|";
  for (std::size_t c = 0; c < m.columns.size(); ++c) o << "---|";
  o << "\n";
  for (std::size_t r = m.rows.size(); r-- > 0;) {  // largest orifice first, as Table 4
    o << "| " << m.rows[r] << " |";
    for (std::size_t c = 0; c < m.columns.size(); ++c) o << " " << cells[r][c] << " |";
    o << "\n";
  }
  o << "\n";
}

bool any(const std::vector<std::vector<std::string>>& cells) {
  for (const auto& row : cells)
    for (const std::string& s : row)
      if (!s.empty()) return true;
  return false;
}

std::string csv_quote(const std::string& s) {
  if (s.find_first_of(",\"") == std::string::npos) return s;
  std::string out = "\"";
  for (char ch : s) out += ch == '"' ? std::string("\"\"") : std::string(1, ch);
  return out + "\"";
}

std::string tex_escape(std::string s) {
  std::string out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s.compare(i, 3, "\u221e") == 0)
      out += "$\\infty$", i += 2;
    else if (s.compare(i, 3, "\u2013") == 0)
      out += "--", i += 2;
    else if (s[i] == '_' || s[i] == '%' || s[i] == '&')
      out += std::string("\\") + s[i];
    else
      out += s[i];
  }
  return out;
}

}  // namespace

std::string render(const Tables& t, TableFormat format) {
  std::ostringstream o;
  if (format == TableFormat::csv && t.statistical) {
    o << "group," << t.row_axis << "," << t.column_axis
      << ",kind,f_crit,ci_lo,ci_hi,p_edge,p_edge_lo,p_edge_hi,mean_p,runs,unstable,non_monotonic,"
         "monotonic_p,design_effect,slow_f,text,stress_arc,paper\n";
    auto num = [](const std::optional<double>& v) { return v ? format_number(*v) : std::string(); };
    for (const Matrix& m : t.matrices)
      for (std::size_t r = m.rows.size(); r-- > 0;)
        for (std::size_t c = 0; c < m.columns.size(); ++c) {
          if (m.kind[r][c] == CellKind::none) continue;
          const StoredCell& sc = m.stored[r][c];
          const double mp = m.mean_p[r][c];
          o << csv_quote(m.group) << "," << m.rows[r] << "," << m.columns[c] << ","
            << to_string(m.kind[r][c]) << "," << num(sc.estimate) << "," << num(sc.ci_lo) << ","
            << num(sc.ci_hi) << "," << num(sc.p_edge) << "," << num(sc.p_edge_lo) << ","
            << num(sc.p_edge_hi) << "," << (std::isnan(mp) ? std::string() : format_number(mp))
            << "," << (m.kind[r][c] == CellKind::pending ? std::string() : std::to_string(sc.runs))
            << ","
            << (m.kind[r][c] == CellKind::pending ? std::string() : std::to_string(sc.unstable))
            << ","
            << (m.kind[r][c] == CellKind::pending ? std::string()
                                                  : std::to_string(sc.non_monotonic ? 1 : 0))
            << "," << num(sc.monotonic_p) << "," << num(sc.design_effect) << "," << num(sc.slow_f)
            << "," << csv_quote(m.dem[r][c]) << "," << to_string(m.arc[r][c]) << ","
            << csv_quote(m.paper[r][c]) << "\n";
        }
    return o.str();
  }
  if (format == TableFormat::csv) {
    o << "group," << t.row_axis << "," << t.column_axis << ",dem,stress_arc,paper\n";
    for (const Matrix& m : t.matrices)
      for (std::size_t r = m.rows.size(); r-- > 0;)
        for (std::size_t c = 0; c < m.columns.size(); ++c)
          if (m.kind[r][c] != CellKind::none)
            o << csv_quote(m.group) << "," << m.rows[r] << "," << m.columns[c] << ","
              << csv_quote(m.dem[r][c]) << "," << to_string(m.arc[r][c]) << ","
              << csv_quote(m.paper[r][c]) << "\n";
    return o.str();
  }
  if (format == TableFormat::tex) {
    for (const Matrix& m : t.matrices) {
      o << "% " << t.name << (m.group.empty() ? "" : " (" + m.group + ")")
        << ": DEM f_crit (Hz); stress-arc prediction and paper value in brackets\n"
        << "\\begin{tabular}{l" << std::string(m.columns.size(), 'c') << "}\n\\hline\n$"
        << t.row_axis << " \\backslash " << t.column_axis << "$ (D)";
      for (const std::string& c : m.columns) o << " & " << c;
      o << " \\\\\n\\hline\n";
      for (std::size_t r = m.rows.size(); r-- > 0;) {
        o << m.rows[r];
        for (std::size_t c = 0; c < m.columns.size(); ++c) {
          o << " & ";
          if (m.kind[r][c] == CellKind::none) continue;
          o << tex_escape(m.dem[r][c]) << " [" << to_string(m.arc[r][c]);
          if (!m.paper[r][c].empty()) o << "; " << tex_escape(m.paper[r][c]);
          o << "]";
        }
        o << " \\\\\n";
      }
      o << "\\hline\n\\end{tabular}\n\n";
    }
    return o.str();
  }
  o << "### " << t.name << "\n\n";
  for (const Matrix& m : t.matrices) {
    if (!m.group.empty()) o << "#### " << m.group << "\n\n";
    md_matrix(
        o, t, m, m.dem,
        t.grid          ? "DEM (this database): discharged fraction at the end of the run"
        : t.probability ? "DEM (this database): P(total) [" +
                              format_number(100.0 * t.probability_settings.confidence) +
                              " % interval] k/n; mean discharged fraction"
        : t.statistical
            ? "DEM (this database): critical frequency f_crit, Hz, where P(total | f) reaches " +
                  format_number(t.settings.level) + ", [" +
                  format_number(100.0 * t.settings.confidence) + " % interval]"
            : "DEM (this database): critical frequency f_crit, Hz");
    std::vector<std::vector<std::string>> arc;
    for (const auto& row : m.arc) {
      arc.emplace_back();
      for (const ArcPrediction p : row) arc.back().push_back(to_string(p));
    }
    md_matrix(o, t, m, arc, "Stress-arc model");
    if (any(m.paper)) md_matrix(o, t, m, m.paper, "Paper (Table 4)");
    if (any(m.agree)) md_matrix(o, t, m, m.agree, "Agreement with the paper");
  }
  if (t.compared > 0)
    o << "**" << t.agreed << " of " << t.compared
      << " paper cells agree**: a paper bracket lo\u2013hi agrees when it overlaps our interval of "
         "f_crit, 0 when our "
         "interval reaches 0 Hz, \u221e(F) when it reaches past F Hz (SPEC section 5).\n\n";
  if (t.grid)
    o << "Cells: the discharged fraction at the end of each run; ... = not yet run. ";
  else if (t.probability)
    o << "Cells: P(total) = k/n, the share of the cell's " << t.probability_settings.replicates
      << " seeds (each its own fill) that discharged totally, with its exact "
         "(Clopper\u2013Pearson) "
      << format_number(100.0 * t.probability_settings.confidence)
      << " % interval; fraction = their mean discharged fraction at the end (a sweep stops a run "
         "at "
         "max(0.9, thresholds.total)); (n left out) = runs that ended unstable or escaped, not "
         "counted; ... = not yet run. ";
  else if (t.statistical)
    o << "Notation: f [lo\u2013hi] = the frequency where the fitted P(total | f) reaches "
      << format_number(t.settings.level) << ", with its "
      << format_number(100.0 * t.settings.confidence)
      << " % interval (Hz; a logistic curve fitted to runs of " << t.settings.replicates
      << " seeds per frequency, docs/statistics.md); 0 (P p [lo\u2013hi]) = P(total | 0) reaches "
         "the level, "
         "\u221e(f) (P p [lo\u2013hi]) = P(total | f_max) does not, with P and its interval; c f = "
         "total but "
         "significantly slower at f; (non-monotonic) = the runs contradict a P rising with f (test "
         "at "
      << format_number(kMonotonicAlpha)
      << "); (n unstable) = runs left out of the fit; ... = not yet run. ";
  else
    o << "Notation: 0 = total discharge without vibration; lo\u2013hi = no significant discharge "
         "at lo, "
         "total at hi; c f = total but significantly slower at f; \u221e(f) = no total discharge "
         "up to "
         "f; (unstable) = a probe ended unstable; ... = not yet run. ";
  o << t.arc_note << ".\n";
  return o.str();
}

namespace {
// A sequential scale that colour-blind readers can read (the viridis end points and middle).
std::array<double, 3> probability_colour(double p) {
  const std::array<std::array<double, 3>, 3> stops{
      {{0.99, 0.91, 0.15}, {0.13, 0.57, 0.55}, {0.27, 0.00, 0.33}}};
  p = std::clamp(p, 0.0, 1.0);
  const double x = (1.0 - p) * 2.0;  // p = 1: yellow; 0.5: teal; 0: purple
  const std::size_t i = std::min<std::size_t>(1, static_cast<std::size_t>(x));
  const double u = x - static_cast<double>(i);
  std::array<double, 3> out{};
  for (int k = 0; k < 3; ++k) out[k] = stops[i][k] + u * (stops[i + 1][k] - stops[i][k]);
  // Pale enough that the black cell text stays readable.
  for (double& v : out) v = 0.45 + 0.55 * v;
  return out;
}
}  // namespace

void write_heatmaps(const Tables& t, const std::string& path) {
  for (std::size_t k = 0; k < t.matrices.size(); ++k) {
    const Matrix& m = t.matrices[k];
    render::HeatMap h;
    h.title = t.name + (m.group.empty() ? "" : " (" + m.group + ")") +
              (t.grid          ? ": discharged fraction"
               : t.probability ? ": P(total)"
                               : ": f_crit (Hz)");
    h.row_label = axis_label(t.row_axis);
    h.column_label = axis_label(t.column_axis);
    h.columns = m.columns;
    for (std::size_t r = m.rows.size(); r-- > 0;) {
      h.rows.push_back(m.rows[r]);
      h.text.push_back(m.dem[r]);
      std::vector<std::array<double, 3>> colours;
      for (std::size_t c = 0; c < m.columns.size(); ++c) {
        const CellKind kind = m.kind[r][c];
        std::array<double, 3> col{1, 1, 1};
        if (kind == CellKind::zero)
          col = {0.55, 0.85, 0.55};
        else if (kind == CellKind::bracket)
          col = {0.98, 0.85, 0.45};
        else if (kind == CellKind::infinite)
          col = {0.93, 0.55, 0.50};
        else if (kind == CellKind::pending)
          col = {0.85, 0.85, 0.85};
        if ((t.statistical || t.probability) && kind != CellKind::pending &&
            std::isfinite(m.mean_p[r][c]))
          col = probability_colour(m.mean_p[r][c]);
        if (kind == CellKind::grid) {
          const double f = std::atof(m.dem[r][c].c_str());
          col = {1.0 - 0.45 * f, 0.55 + 0.3 * f, 0.5};
        }
        colours.push_back(col);
      }
      h.rgb.push_back(colours);
    }
    if (t.probability)
      h.legend = {{"P(total) 1", probability_colour(1.0)},
                  {"0.5", probability_colour(0.5)},
                  {"0", probability_colour(0.0)},
                  {"pending", {0.85, 0.85, 0.85}}};
    else if (t.statistical)
      h.legend = {{"mean P(total | f), 0 to f_max: 1", probability_colour(1.0)},
                  {"0.5", probability_colour(0.5)},
                  {"0: never total", probability_colour(0.0)},
                  {"pending", {0.85, 0.85, 0.85}}};
    else if (t.grid)
      h.legend = {{"1: total discharge", {0.55, 0.85, 0.5}},
                  {"0: no discharge", {1.0, 0.55, 0.5}},
                  {"pending", {0.85, 0.85, 0.85}}};
    else
      h.legend = {{"0: flows without vibration", {0.55, 0.85, 0.55}},
                  {"lo-hi: flows above f_crit", {0.98, 0.85, 0.45}},
                  {"infinite: no total discharge up to f_max", {0.93, 0.55, 0.50}},
                  {"pending", {0.85, 0.85, 0.85}}};
    std::string file = path;
    if (t.matrices.size() > 1) {
      const auto dot = file.rfind(".png");
      file = (dot == std::string::npos ? file : file.substr(0, dot)) + "-" + std::to_string(k + 1) +
             ".png";
    }
    render::write_heatmap_png(h, file);
  }
}

namespace {

// Probability sweeps: P(total) against the row axis, one line per column value.
int write_probability_curves(const Tables& t, const std::string& dir) {
  int written = 0;
  for (std::size_t g = 0; g < t.matrices.size(); ++g) {
    const Matrix& m = t.matrices[g];
    render::LinePlot plot;
    plot.title = t.name + (m.group.empty() ? "" : " (" + m.group + ")") + ": P(total), " +
                 format_number(100.0 * t.probability_settings.confidence) + " % interval dashed";
    plot.x_label = axis_label(t.row_axis);
    plot.y_label = "P(total)";
    for (std::size_t c = 0; c < m.columns.size(); ++c) {
      const auto colour = render::palette(c);
      render::Series mid{t.column_axis + " = " + m.columns[c], {}, {}, colour};
      render::Series lo{"", {}, {}, colour, true}, hi{"", {}, {}, colour, true};
      render::Series dots{"", {}, {}, colour, false, 4.0};
      for (std::size_t r = 0; r < m.rows.size(); ++r) {
        const BinomialEstimate& e = m.p_total[r][c];
        if (m.kind[r][c] != CellKind::probability || !std::isfinite(e.p)) continue;
        const double x = std::atof(m.rows[r].c_str());
        mid.x.push_back(x), mid.y.push_back(e.p);
        dots.x.push_back(x), dots.y.push_back(e.p);
        lo.x.push_back(x), lo.y.push_back(e.lo);
        hi.x.push_back(x), hi.y.push_back(e.hi);
      }
      if (mid.x.empty()) continue;
      plot.series.insert(plot.series.end(), {mid, lo, hi, dots});
    }
    if (plot.series.empty()) continue;
    const std::string name =
        t.matrices.size() > 1 ? "p_total-" + std::to_string(g + 1) + ".png" : "p_total.png";
    try {
      render::write_png(plot, (std::filesystem::path(dir) / name).string());
    } catch (const std::runtime_error& e) {
      throw InputError("--curves", e.what());
    }
    ++written;
  }
  return written;
}

}  // namespace

int write_curves(const Store& store, const Tables& t, const std::string& dir) {
  if (!t.statistical && !t.probability)
    throw InputError("--curves",
                     "the sweep is neither statistical nor probability: it has no P(total)");
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec || !std::filesystem::is_directory(dir))
    throw InputError("--curves", "cannot create folder '" + dir + "'");
  if (t.probability) return write_probability_curves(t, dir);
  std::map<int, std::vector<StoredRun>> runs;
  for (StoredRun& r : store.runs()) runs[r.cell].push_back(std::move(r));
  const std::uint64_t base_seed = store.definition()["scene"].value("seed", std::uint64_t{1});
  int written = 0;
  for (const StoredCell& c : store.cells()) {
    if (!c.done || c.method != "statistical") continue;
    const std::vector<FitPoint> fit = store.fit_curve(c.cell);
    const std::uint64_t cell_seed = c.params.value("seed", base_seed);
    render::LinePlot plot;
    std::string name = "cell" + std::to_string(c.cell);
    std::string title;
    for (const auto& [k, v] : c.params.items()) {
      name += "_" + k + value_key(v);
      title += (title.empty() ? "" : ", ") + k + " = " + value_key(v);
    }
    plot.title = t.name + ": " + title + ": f_crit " + c.f_crit;
    plot.x_label = "f (Hz)";
    plot.y_label = "P(total | f)";
    render::Series median{"fitted P(total | f)", {}, {}, {0.13, 0.40, 0.67}};
    render::Series lo{
        format_number(100.0 * t.settings.confidence) + " % band", {}, {}, {0.13, 0.40, 0.67}, true};
    render::Series hi{"", {}, {}, {0.13, 0.40, 0.67}, true};
    for (const FitPoint& p : fit) {
      median.x.push_back(p.f), median.y.push_back(p.p);
      lo.x.push_back(p.f), lo.y.push_back(p.lo);
      hi.x.push_back(p.f), hi.y.push_back(p.hi);
    }
    render::Series points{"runs (1: total, 0: not)", {}, {}, {0.0, 0.0, 0.0}, false, 2.5};
    render::Series share{"share total at f", {}, {}, {0.84, 0.37, 0.0}, false, 5.0};
    std::map<double, std::pair<int, int>> counts;  // f -> (total, counted)
    for (const StoredRun& r : runs[c.cell]) {
      if (r.status != dem::RunStatus::ok) continue;
      const bool total = r.flow == "total";
      // Replicates apart, so that coinciding runs show.
      const int reps = std::max(1, t.settings.replicates);
      const auto replicate =
          static_cast<double>((r.seed - cell_seed) % static_cast<std::uint64_t>(reps)) / reps;
      const double spread = 0.1 * replicate;
      points.x.push_back(std::clamp(r.f + 0.025 * t.f_max * (replicate - 0.5), 0.0, t.f_max));
      points.y.push_back(total ? 1.0 - spread : spread);
      auto& [k, n] = counts[r.f];
      k += total ? 1 : 0;
      ++n;
    }
    for (const auto& [f, kn] : counts)
      share.x.push_back(f), share.y.push_back(static_cast<double>(kn.first) / kn.second);
    plot.series = {median, lo, hi, points, share};
    const std::string file = (std::filesystem::path(dir) / (name + ".png")).string();
    try {
      render::write_png(plot, file);
    } catch (const std::runtime_error& e) {
      throw InputError("--curves", e.what());
    }
    ++written;
  }
  return written;
}

}  // namespace hopperflow::sweeps
