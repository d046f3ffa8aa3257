// The tables of table.hpp rendered: as Markdown, CSV or LaTeX text (render), as heat maps, and
// as the P(total) curves of statistical and probability sweeps.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <optional>
#include <sstream>

#include "common/format.hpp"
#include "common/input_error.hpp"
#include "io/scene_json.hpp"
#include "render/heatmap.hpp"
#include "render/line_plot.hpp"
#include "sweeps/table.hpp"

namespace hopperflow::sweeps {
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

// CSV of a statistical sweep: every cell's numbers, one row a cell.
std::string statistical_csv(const Tables& t) {
  std::ostringstream o;
  o << "group," << t.row_axis << "," << t.column_axis
    << ",kind,f_crit,ci_lo,ci_hi,p_zero,p_infinite,p0,p0_lo,p0_hi,p_max,p_max_lo,p_max_hi,f_on,"
       "f_on_lo,f_on_hi,p_effect,rho,fit_p,runs,unstable,non_monotonic,monotonic_p,slow_f,decide,"
       "text,onset,first_break,vibration,stress_arc,paper\n";
  auto num = [](const std::optional<double>& v) { return v ? format_number(*v) : std::string(); };
  auto est = [&](const std::optional<Estimate>& e) {
    return e ? num(e->median) + "," + num(e->lo) + "," + num(e->hi) : std::string(",,");
  };
  for (const Matrix& m : t.matrices)
    for (std::size_t r = m.rows.size(); r-- > 0;)
      for (std::size_t c = 0; c < m.columns.size(); ++c) {
        if (m.kind[r][c] == CellKind::none) continue;
        const StoredCell& sc = m.stored[r][c];
        const bool pending = m.kind[r][c] == CellKind::pending;
        auto count = [&](int v) { return pending ? std::string() : std::to_string(v); };
        o << csv_quote(m.group) << "," << m.rows[r] << "," << m.columns[c] << ","
          << to_string(m.kind[r][c]) << "," << num(sc.estimate) << "," << num(sc.ci_lo) << ","
          << num(sc.ci_hi) << "," << num(sc.p_zero) << "," << num(sc.p_infinite) << ","
          << est(sc.p0) << "," << est(sc.p_max) << "," << est(sc.f_on) << "," << num(sc.p_effect)
          << "," << num(sc.rho) << "," << num(sc.fit_p) << "," << count(sc.runs) << ","
          << count(sc.unstable) << "," << count(sc.non_monotonic ? 1 : 0) << ","
          << num(sc.monotonic_p) << "," << num(sc.slow_f) << "," << csv_quote(sc.decide) << ","
          << csv_quote(m.dem[r][c]) << "," << csv_quote(m.onset[r][c]) << ","
          << csv_quote(m.first_break_by_f[r][c]) << "," << csv_quote(m.vibration[r][c]) << ","
          << to_string(m.arc[r][c]) << "," << csv_quote(m.paper[r][c]) << "\n";
      }
  return o.str();
}

// CSV of the other sweeps: the DEM's entry, the stress-arc prediction and the paper's value.
std::string plain_csv(const Tables& t) {
  std::ostringstream o;
  o << "group," << t.row_axis << "," << t.column_axis
    << ",dem,vibration,first_break,stress_arc,paper\n";
  for (const Matrix& m : t.matrices)
    for (std::size_t r = m.rows.size(); r-- > 0;)
      for (std::size_t c = 0; c < m.columns.size(); ++c)
        if (m.kind[r][c] != CellKind::none)
          o << csv_quote(m.group) << "," << m.rows[r] << "," << m.columns[c] << ","
            << csv_quote(m.dem[r][c]) << "," << csv_quote(m.vibration[r][c]) << ","
            << csv_quote(m.first_break[r][c]) << "," << to_string(m.arc[r][c]) << ","
            << csv_quote(m.paper[r][c]) << "\n";
  return o.str();
}

// LaTeX: a tabular per matrix, the stress-arc prediction and the paper's value in brackets.
std::string tex_tables(const Tables& t) {
  std::ostringstream o;
  for (const Matrix& m : t.matrices) {
    o << "% " << t.name << (m.group.empty() ? "" : " (" + m.group + ")")
      << ": DEM f_crit (Hz); stress-arc prediction and paper value in brackets\n"
      << "\\begin{tabular}{l" << std::string(m.columns.size(), 'c') << "}\n\\hline\n$" << t.row_axis
      << " \\backslash " << t.column_axis << "$ (D)";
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

// The title of a matrix's DEM entries in Markdown.
std::string dem_title(const Tables& t) {
  return t.grid          ? "DEM (this database): discharged fraction at the end of the run"
         : t.probability ? "DEM (this database): P(total) [" +
                               format_number(100.0 * t.probability_settings.confidence) +
                               " % interval] k/n; mean discharged fraction"
         : t.statistical ? "DEM (this database): f_crit, Hz, where P(total | f) reaches " +
                               format_number(t.settings.level) + " [" +
                               format_number(100.0 * t.settings.confidence) +
                               " % interval], or 0, \u221e, undetermined"
                         : "DEM (this database): critical frequency f_crit, Hz";
}

// The title of a statistical matrix's onset entries in Markdown.
std::string onset_title(const Tables& t) {
  return "DEM (this database): P0 = P(total | 0), onset f_on (half of the rise), plateau P_max [" +
         format_number(100.0 * t.settings.confidence) + " % intervals]";
}

// The title of a matrix's vibration entries in Markdown.
std::string vibration_title(const Tables& t) {
  return std::string(t.grid || t.probability ? "Vibration at the cell's f"
                                             : "Vibration at f_crit (and its interval)") +
         ": \u0393 = A (2\u03c0f)\u00b2 / g, peak surface speed v = 2\u03c0Af, cycles f (t_end "
         "\u2212 t_vib) in the window";
}

// The title of a probability matrix's first breaks in Markdown.
std::string break_title(const Tables& t) {
  if (t.statistical)
    return "Time from t_vib to the first break (10 % discharged) at f_max: Kaplan\u2013Meier "
           "median [" +
           format_number(100.0 * t.settings.confidence) +
           " % interval], runs that did not break censored at their end or early stop; runs that "
           "broke (every probed frequency: the CSV's first_break, `--curves`, the report)";
  return "Time from t_vib to the first break (10 % discharged): Kaplan\u2013Meier median [" +
         format_number(100.0 * t.probability_settings.confidence) +
         " % interval], runs that did not break censored at their end; runs that broke";
}

// The paragraph under the Markdown tables: the agreement count, the notation, the stress-arc note.
void md_notes(std::ostringstream& o, const Tables& t) {
  if (t.compared > 0)
    o << "**" << t.agreed << " of " << t.compared
      << " paper values lie in the central 90 % of our packings' bisections**: a bracket "
         "lo\u2013hi when its midpoint lies between our 5th and 95th percentiles, 0 when at least "
         "5 % of ours are 0, \u221e(F) when at least 5 % of ours do not discharge totally up to F "
         "(SPEC section 4); pct = the paper value's mid-rank percentile among ours.\n\n";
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
    o << "Notation (docs/statistics.md): the onset model fitted to runs of "
      << t.settings.replicates << " seeds per probed frequency, "
      << format_number(100.0 * t.settings.confidence)
      << " % intervals. f [lo\u2013hi] = where P(total | f) reaches "
      << format_number(t.settings.level)
      << " (a bound 0 or f_max+ when the interval reaches flowing unvibrated or not by f_max); "
         "0 = P0 reaches it, \u221e(f) = P does not by f, each stated only at that confidence, "
         "else undetermined with what would decide it; P0, on f [lo\u2013hi] Hz, P_max = the "
         "start, the onset (half of the rise) and the plateau; no onset = vibration raises P by "
         "less than 0.1; on a\u2013b Hz (not probed) = the onset lies in a gap no run probed; c "
         "f = total but significantly slower at f; (non-monotonic), (misfit, p) = the runs "
         "contradict a rising P or the model (tests at "
      << format_number(kMonotonicAlpha)
      << "); (n unstable) = runs left out of the fit; ... = not yet run. ";
  else
    o << "Notation: 0 = total discharge without vibration; lo\u2013hi = no significant discharge "
         "at lo, "
         "total at hi; c f = total but significantly slower at f; \u221e(f) = no total discharge "
         "up to "
         "f; (unstable) = a probe ended unstable; ... = not yet run. ";
  o << t.arc_note << ".\n";
}

// Markdown: per matrix the DEM's entries, the stress-arc prediction, the paper's values and the
// agreement with them, then the notes.
std::string markdown(const Tables& t) {
  std::ostringstream o;
  o << "### " << t.name << "\n\n";
  if (t.protocol) {
    const ProtocolMatrix& p = *t.protocol;
    Matrix view;  // md_matrix reads the rows and columns of a matrix
    view.rows = p.rows, view.columns = p.columns;
    const std::string n = std::to_string(p.packings);
    md_matrix(o, t, view, p.ours, "The paper's protocol (bisection) on " + n + " packings: ours");
    md_matrix(o, t, view, p.paper, "Paper (Table 4): one packing");
    md_matrix(o, t, view, p.comparison,
              "The paper's value among our " + n + " bisections: percentile, agreement");
  }
  for (const Matrix& m : t.matrices) {
    if (!m.group.empty()) o << "#### " << m.group << "\n\n";
    md_matrix(o, t, m, m.dem, dem_title(t));
    if (t.statistical) md_matrix(o, t, m, m.onset, onset_title(t));
    std::vector<std::vector<std::string>> arc;
    for (const auto& row : m.arc) {
      arc.emplace_back();
      for (const ArcPrediction p : row) arc.back().push_back(to_string(p));
    }
    md_matrix(o, t, m, arc, "Stress-arc model");
    md_matrix(o, t, m, m.vibration, vibration_title(t));
    if (t.probability || t.statistical) md_matrix(o, t, m, m.first_break, break_title(t));
    if (any(m.paper)) md_matrix(o, t, m, m.paper, "Paper (Table 4)");
  }
  md_notes(o, t);
  return o.str();
}

}  // namespace

std::string render(const Tables& t, TableFormat format) {
  if (format == TableFormat::csv) return t.statistical ? statistical_csv(t) : plain_csv(t);
  if (format == TableFormat::tex) return tex_tables(t);
  return markdown(t);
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
        if (t.probability && kind != CellKind::pending && std::isfinite(m.mean_p[r][c]))
          col = probability_colour(m.mean_p[r][c]);
        if (t.statistical && m.stored[r][c].p_max)
          col = probability_colour(m.stored[r][c].p_max->median);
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
      h.legend = {{"plateau P_max: 1", probability_colour(1.0)},
                  {"0.5", probability_colour(0.5)},
                  {"0: vibration never empties it", probability_colour(0.0)},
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
  std::map<int, dem::Scene> scenes;
  for (const Cell& cell : expand(sweep_from_json(store.definition(), "stored definition:", ".")))
    scenes[cell.index] = cell.scene;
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
      const bool total = r.flow == FlowClass::total;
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
    const dem::Scene& scene = scenes.at(c.cell);
    write_first_break_plot(first_break_curves(runs[c.cell], scene, t.settings.confidence),
                           scene.t_end - scene.t_vib, t.settings.confidence,
                           plot.title + ": first break",
                           (std::filesystem::path(dir) / (name + "-first-break.png")).string());
    written += 2;
  }
  return written;
}

}  // namespace hopperflow::sweeps
