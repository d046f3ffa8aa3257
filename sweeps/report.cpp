#include "sweeps/report.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>

#include "common/files.hpp"
#include "common/input_error.hpp"
#include "sweeps/report_assets.hpp"
#include "sweeps/table.hpp"

namespace hopperflow::sweeps {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

// Rounds to `digits` decimals: the page shows three, and shorter numbers keep it small.
double rounded(double v, int digits) {
  const double scale = std::pow(10.0, digits);
  return std::round(v * scale) / scale;
}

json number_or_null(double v, int digits = 4) {
  return std::isfinite(v) ? json(rounded(v, digits)) : json(nullptr);
}

json optional_number(const std::optional<double>& v, int digits = 4) {
  return v ? number_or_null(*v, digits) : json(nullptr);
}

// The files of one `run --out` folder, keyed by the run they came from.
struct RunFolder {
  json scene;
  std::vector<fs::path> files;
};

std::vector<RunFolder> scan_run_dirs(const std::vector<std::string>& dirs) {
  std::vector<RunFolder> found;
  auto add = [&found](const fs::path& dir) {
    const fs::path result = dir / "result.json";
    if (!fs::is_regular_file(result)) return;
    std::ifstream in(result);
    const json doc = json::parse(in, nullptr, false);
    if (doc.is_discarded() || !doc.contains("scene")) return;
    RunFolder folder{doc["scene"], {}};
    for (const auto& entry : fs::directory_iterator(dir)) {
      const std::string ext = entry.path().extension().string();
      if (entry.is_regular_file() && (ext == ".png" || ext == ".csv" || ext == ".vtk"))
        folder.files.push_back(entry.path());
    }
    std::sort(folder.files.begin(), folder.files.end());
    found.push_back(std::move(folder));
  };
  for (const std::string& d : dirs) {
    if (!fs::is_directory(d)) throw InputError("--runs", "no folder '" + d + "'");
    add(d);
    for (const auto& entry : fs::directory_iterator(d))
      if (entry.is_directory()) add(entry.path());
  }
  return found;
}

bool same_value(const json& a, const json& b) {
  if (a.is_number() && b.is_number()) return std::abs(a.get<double>() - b.get<double>()) <= 1e-9;
  return a == b;
}

// Whether a `run --out` folder's scene is this run: the cell's axis values, f and seed.
bool folder_is_run(const RunFolder& folder, const json& params, const StoredRun& run) {
  const json& s = folder.scene;
  if (!s.contains("f") || !same_value(s["f"], json(run.f))) return false;
  if (!s.contains("seed") || !same_value(s["seed"], json(run.seed))) return false;
  for (const auto& [name, value] : params.items())
    if (!s.contains(name) || !same_value(s[name], value)) return false;
  return true;
}

json run_json(const StoredRun& r) {
  return {{"id", r.run_id},
          {"f", rounded(r.f, 3)},
          {"seed", r.seed},
          {"flow", to_string(r.flow)},
          {"status", dem::to_string(r.status)},
          {"gamma", rounded(r.gamma, 4)},
          {"speed", rounded(r.peak_speed * 1e3, 3)},
          {"cycles", rounded(r.cycles, 2)},
          {"fraction", rounded(r.fraction, 4)},
          {"t10", optional_number(r.t10)},
          {"t50", optional_number(r.t50)},
          {"t90", optional_number(r.t90)},
          {"overlap", rounded(r.max_overlap, 4)},
          {"N", r.N},
          {"seconds", rounded(r.wall_seconds, 1)},
          {"finished", r.finished_at}};
}

json cell_json(const StoredCell& c) {
  json j = {
      {"params", c.params}, {"done", c.done}, {"f_crit", c.f_crit}, {"kind", to_string(c.kind)}};
  j["estimate"] = optional_number(c.estimate, 2);
  j["ci_lo"] = optional_number(c.ci_lo, 2);
  j["ci_hi"] = optional_number(c.ci_hi, 2);
  j["f_lo"] = optional_number(c.lo, 2);
  j["f_hi"] = optional_number(c.hi, 2);
  j["runs"] = json::array();
  j["fit"] = json::array();
  return j;
}

json matrix_json(const Matrix& m, bool probability) {
  json cells = json::array();
  for (std::size_t r = 0; r < m.rows.size(); ++r) {
    json row = json::array();
    for (std::size_t c = 0; c < m.columns.size(); ++c) {
      if (m.cell_id[r][c] < 0) {
        row.push_back(nullptr);
        continue;
      }
      json cell = {{"id", m.cell_id[r][c]},           {"text", m.dem[r][c]},
                   {"kind", to_string(m.kind[r][c])}, {"arc", to_string(m.arc[r][c])},
                   {"paper", m.paper[r][c]},          {"onset", m.onset[r][c]}};
      // The colour: P(total) of a probability cell, the plateau P_max of a statistical one.
      const std::optional<Estimate>& p_max = m.stored[r][c].p_max;
      cell["p"] = number_or_null(p_max ? p_max->median : m.mean_p[r][c], 3);
      if (probability) {
        cell["p_lo"] = number_or_null(m.p_total[r][c].lo, 3);
        cell["p_hi"] = number_or_null(m.p_total[r][c].hi, 3);
      }
      row.push_back(std::move(cell));
    }
    cells.push_back(std::move(row));
  }
  return {{"group", m.group}, {"rows", m.rows}, {"columns", m.columns}, {"cells", cells}};
}

const char* mode_name(const Tables& t) {
  if (t.probability) return "probability";
  if (t.grid) return "grid";
  return "fcrit";
}

// `<` written as its JSON escape, so no text in the data can end the script element it sits in.
std::string script_safe(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (char ch : text) {
    if (ch == '<')
      out += "\\u003c";
    else
      out += ch;
  }
  return out;
}

// The template with each marker replaced by its text, markers taken in the order they stand in
// the template, so that no inserted text is searched for a later marker.
std::string fill(std::string_view page,
                 const std::vector<std::pair<std::string, std::string>>& parts) {
  std::string out;
  std::size_t from = 0;
  for (const auto& [marker, text] : parts) {
    const std::size_t at = page.find(marker, from);
    if (at == std::string_view::npos)
      throw std::logic_error("report template lacks " + marker + " in order");
    out.append(page.substr(from, at - from)).append(text);
    from = at + marker.size();
  }
  return out.append(page.substr(from));
}

std::string html_text(const std::string& text) {
  std::string out;
  for (char ch : text) {
    if (ch == '<')
      out += "&lt;";
    else if (ch == '>')
      out += "&gt;";
    else if (ch == '&')
      out += "&amp;";
    else
      out += ch;
  }
  return out;
}

// Each cell's first-break curves (table.hpp, first_break_curves) as
// "survival": [{"f", "t": [...], "s", "lo", "hi", "n", "events", "t_last"}], by frequency.
void add_first_breaks(json& cells, const std::map<int, std::vector<StoredRun>>& runs_of,
                      const json& def, double confidence) {
  if (runs_of.empty()) return;
  std::map<int, dem::Scene> scenes;
  for (const Cell& cell : expand(sweep_from_json(def, "stored definition:", ".")))
    scenes[cell.index] = cell.scene;
  for (const auto& [id, runs] : runs_of) {
    const dem::Scene& scene = scenes.at(id);
    json survival = json::array();
    for (const auto& [f, c] : first_break_curves(runs, scene, confidence)) {
      json t = json::array(), s = json::array(), lo = json::array(), hi = json::array();
      for (std::size_t i = 0; i < c.t.size(); ++i) {
        t.push_back(rounded(c.t[i], 5)), s.push_back(rounded(c.s[i], 4));
        lo.push_back(rounded(c.lo[i], 4)), hi.push_back(rounded(c.hi[i], 4));
      }
      survival.push_back({{"f", rounded(f, 3)},
                          {"t", t},
                          {"s", s},
                          {"lo", lo},
                          {"hi", hi},
                          {"n", c.at_risk},
                          {"events", c.events},
                          {"t_last", rounded(scene.t_end - scene.t_vib, 4)}});
    }
    cells[std::to_string(id)]["survival"] = std::move(survival);
  }
}

}  // namespace

bool sweep_running(const std::string& path) {
  const int fd = ::open(sweep_lock_path(path).c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return false;
  const bool held = ::flock(fd, LOCK_SH | LOCK_NB) != 0 && errno == EWOULDBLOCK;
  ::close(fd);
  return held;
}

json report_data(const Store& store, const std::string& path,
                 const std::vector<std::string>& run_dirs, const std::string& out) {
  const Tables t = build_tables(store);
  const json def = store.definition();
  json d = {
      {"file", path},
      {"name", t.name},
      {"description", def.value("description", std::string())},
      {"definition", def},
      {"hash", store.hash()},
      {"code_version", store.code_version()},
      {"created_at", store.created_at()},
      {"mode", mode_name(t)},
      {"method", t.statistical ? "statistical" : (t.probability || t.grid ? "" : "bisection")},
      {"f_max", t.f_max},
      {"level", t.settings.level},
      {"confidence", t.probability ? t.probability_settings.confidence : t.settings.confidence},
      {"row_axis", t.row_axis},
      {"column_axis", t.column_axis},
      {"arc_note", t.arc_note},
      {"compared", t.compared},
      {"agreed", t.agreed},
      {"running", sweep_running(path)}};
  d["matrices"] = json::array();
  for (const Matrix& m : t.matrices) d["matrices"].push_back(matrix_json(m, t.probability));

  json cells = json::object();
  int settled = 0;
  std::map<int, json> params;
  const std::vector<StoredCell> stored = store.cells();
  for (const StoredCell& c : stored) {
    cells[std::to_string(c.cell)] = cell_json(c);
    params[c.cell] = c.params;
    settled += c.done ? 1 : 0;
    if (t.statistical && c.done)
      for (const FitPoint& p : store.fit_curve(c.cell))
        cells[std::to_string(c.cell)]["fit"].push_back(
            {rounded(p.f, 2), rounded(p.p, 4), rounded(p.lo, 4), rounded(p.hi, 4)});
  }
  const std::vector<RunFolder> folders = scan_run_dirs(run_dirs);
  std::map<int, std::vector<StoredRun>> runs_of;  // for the first-break curves
  std::map<std::string, int> flows;
  std::string first, last;
  const std::vector<StoredRun> all_runs = store.runs();
  for (const StoredRun& r : all_runs) {
    json run = run_json(r);
    run["files"] = json::array();
    for (const RunFolder& folder : folders)
      if (folder_is_run(folder, params[r.cell], r))
        for (const fs::path& file : folder.files)
          run["files"].push_back({{"name", file.filename().string()},
                                  {"href", fs::proximate(file, out).generic_string()}});
    cells[std::to_string(r.cell)]["runs"].push_back(std::move(run));
    ++flows[r.status == dem::RunStatus::ok ? to_string(r.flow) : "left out"];
    if (first.empty() || r.finished_at < first) first = r.finished_at;
    if (r.finished_at > last) last = r.finished_at;
    if (t.statistical || t.probability) runs_of[r.cell].push_back(r);
  }
  add_first_breaks(cells, runs_of, def, d["confidence"].get<double>());
  d["cells"] = std::move(cells);
  d["progress"] = {{"cells", stored.size()}, {"settled", settled},
                   {"flows", flows},         {"run_seconds", rounded(batch_seconds(all_runs), 1)},
                   {"first_run", first},     {"last_run", last}};
  json curves = json::object();
  for (const auto& [id, points] : store.curves(kReportCurvePoints)) {
    json xy = json::array();
    for (const CurvePoint& p : points) xy.push_back({rounded(p.t, 4), rounded(p.fraction, 4)});
    curves[std::to_string(id)] = std::move(xy);
  }
  d["curves"] = std::move(curves);
  return d;
}

std::string render_report(const std::vector<json>& databases, int refresh) {
  std::string title;
  for (const json& d : databases)
    title += (title.empty() ? "" : ", ") + d.value("name", std::string("?"));
  const std::string meta =
      refresh > 0 ? "<meta http-equiv=\"refresh\" content=\"" + std::to_string(refresh) + "\">"
                  : "";
  return fill(report_assets::kPage,
              {{"@REFRESH@", meta},
               {"@TITLE@", "hopperflow report: " + html_text(title)},
               {"/*@STYLE@*/", std::string(report_assets::kStyle)},
               {"/*@DATA@*/", script_safe(json{{"databases", databases}, {"refresh", refresh}}.dump(
                                  -1, ' ', false, json::error_handler_t::replace))},
               {"/*@CHART_JS@*/", std::string(report_assets::kChartJs)},
               {"/*@SCRIPT@*/", std::string(report_assets::kScript)}});
}

std::string write_report(const ReportOptions& o) {
  if (o.dbs.empty()) throw InputError("--db", "give at least one sweep database");
  std::vector<json> databases;
  for (const std::string& db : o.dbs) {
    if (!fs::is_regular_file(db)) throw InputError("--db", "no database '" + db + "'");
    const Store store(db, true);
    if (store.definition().is_null())
      throw InputError("--db", "'" + db + "' holds no hopperflow sweep");
    databases.push_back(report_data(store, db, o.run_dirs, o.out));
  }
  const std::string page = render_report(databases, o.refresh);
  std::string target = (fs::path(o.out) / "index.html").string();
  replace_file(target, page);
  return target;
}

}  // namespace hopperflow::sweeps
