#include "sweeps/summary.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <utility>

#include "common/format.hpp"
#include "common/input_error.hpp"
#include "dem/scene.hpp"
#include "sweeps/table.hpp"

namespace hopperflow::sweeps {
namespace {

// A claim's database read once: its definition, cells and tables.
struct Source {
  std::string path;
  SweepSpec spec;
  std::vector<Cell> cells;
  Tables tables;
  std::map<int, std::pair<double, int>> fraction;  // cell -> (sum of fractions, runs that count)
  int physics = 0;
};

Source open_source(const std::string& path, const std::string& root, const std::string& where) {
  const std::string full = (std::filesystem::path(root) / path).string();
  if (!std::filesystem::exists(full)) throw InputError(where + ".db", "no file '" + full + "'");
  const Store store(full, true);
  const nlohmann::json def = store.definition();
  if (def.is_null()) throw InputError(where + ".db", "'" + full + "' holds no hopperflow sweep");
  Source s{path, sweep_from_json(def, full + ": stored definition:", "."), {}, {}, {}, 0};
  s.cells = expand(s.spec);
  s.tables = build_tables(store);
  s.physics = provenance_of(s.spec, store.hash()).physics;
  for (const StoredRun& r : store.runs())
    if (r.status == dem::RunStatus::ok) {
      auto& [sum, n] = s.fraction[r.cell];
      sum += r.fraction, ++n;
    }
  return s;
}

// The settled cell of `src` whose parameters include every member of `params`, as the tables
// hold it: its matrix and position. Throws unless exactly one cell matches.
struct Found {
  const Matrix* m = nullptr;
  std::size_t r = 0, c = 0;
  int cell = 0;
};

std::vector<int> matching(const Source& src, const nlohmann::json& params) {
  std::vector<int> matches;
  for (const Cell& cell : src.cells) {
    bool all = true;
    for (const auto& [key, value] : params.items())
      all = all && cell.params.contains(key) && value_key(cell.params[key]) == value_key(value);
    if (all) matches.push_back(cell.index);
  }
  return matches;
}

Found find_cell(const Source& src, const nlohmann::json& params, const std::string& where) {
  const std::vector<int> matches = matching(src, params);
  if (matches.size() != 1)
    throw InputError(where + ".params", std::to_string(matches.size()) + " cells of '" + src.path +
                                            "' match " + params.dump() + " (one must)");
  for (const Matrix& m : src.tables.matrices)
    for (std::size_t r = 0; r < m.rows.size(); ++r)
      for (std::size_t c = 0; c < m.columns.size(); ++c)
        if (m.cell_id[r][c] == matches[0]) {
          if (m.kind[r][c] == CellKind::pending || m.kind[r][c] == CellKind::none)
            throw InputError(where + ".params",
                             "the cell " + params.dump() + " of '" + src.path + "' is not settled");
          return {&m, r, c, matches[0]};
        }
  throw InputError(where + ".params", "the cell " + params.dump() + " is in no table");
}

std::string text_of(const nlohmann::json& j, const std::string& key, const std::string& where) {
  if (!j.contains(key) || !j[key].is_string())
    throw InputError(where + "." + key, "required, a string");
  return j[key].get<std::string>();
}

const nlohmann::json& array_of(const nlohmann::json& j, const std::string& key,
                               const std::string& where) {
  if (!j.contains(key) || !j[key].is_array() || j[key].empty())
    throw InputError(where + "." + key, "required, a non-empty array");
  return j[key];
}

std::string physics_note(const Source& s) {
  return s.physics == dem::kPhysicsVersion ? std::string()
                                           : " (physics " + std::to_string(s.physics) + ")";
}

// Yes / no / cannot say over the cells' own verdicts (1 on the paper's side, -1 on the other,
// 0 undecided).
std::string verdict_of(const std::vector<int>& sides) {
  bool against = false, open = false;
  for (const int v : sides) against = against || v < 0, open = open || v == 0;
  return against ? "no" : open ? "cannot say" : "yes";
}

std::string share_verdict(int in, int of) {
  if (of == 0) return "cannot say";
  if (in == of) return "yes";
  return in == 0 ? "no" : "partly (" + std::to_string(in) + " of " + std::to_string(of) + ")";
}

SummaryRow outcome_row(const nlohmann::json& claim, const std::string& root,
                       const std::string& where) {
  const Source src = open_source(text_of(claim, "db", where), root, where);
  if (!src.tables.probability)
    throw InputError(where + ".db", "'" + src.path + "' holds no probability sweep");
  std::vector<int> sides;
  std::string ours;
  const nlohmann::json& cells = array_of(claim, "cells", where);
  for (std::size_t i = 0; i < cells.size(); ++i) {
    const std::string at = where + ".cells[" + std::to_string(i) + "]";
    const std::string expect = text_of(cells[i], "expect", at);
    if (expect != "total" && expect != "arch" && expect != "partial")
      throw InputError(at + ".expect", "must be total, arch or partial");
    if (!cells[i].contains("params") || !cells[i]["params"].is_object())
      throw InputError(at + ".params", "required, an object of parameter values");
    const Found f = find_cell(src, cells[i]["params"], at);
    const BinomialEstimate& p = f.m->p_total[f.r][f.c];
    const auto counted = src.fraction.find(f.cell);
    const int n = counted == src.fraction.end() ? 0 : counted->second.second;
    const double mean = n > 0 ? counted->second.first / n : 0.0;
    // 1 on the paper's side, -1 on the other, 0 undecided (or no run counts).
    const bool decided = n > 0 && (expect == "partial" || p.lo > 0.5 || p.hi < 0.5);
    const bool agrees =
        expect == "partial" ? mean >= 0.1 && mean <= 0.9 : (p.lo > 0.5) == (expect == "total");
    sides.push_back(!decided ? 0 : agrees ? 1 : -1);
    if (!ours.empty()) ours += "; ";
    ours += (cells[i].contains("label") ? text_of(cells[i], "label", at) + ": " : "") +
            f.m->dem[f.r][f.c];
  }
  return {text_of(claim, "claim", where), text_of(claim, "paper", where), ours + physics_note(src),
          verdict_of(sides),
          "P(total)'s 90 % interval on the paper's side of 0.5 in every cell (partial: mean "
          "fraction 0.1–0.9)"};
}

SummaryRow protocol_row(const nlohmann::json& claim, const std::string& root,
                        const std::string& where) {
  const Source src = open_source(text_of(claim, "db", where), root, where);
  const Tables& t = src.tables;
  if (!t.protocol)
    throw InputError(where + ".db", "'" + src.path + "' holds no bisection sweep over seeds");
  std::string cells;
  for (std::size_t r = 0; r < t.protocol->rows.size(); ++r)
    for (std::size_t c = 0; c < t.protocol->columns.size(); ++c) {
      const std::string& cmp = t.protocol->comparison[r][c];
      if (cmp.empty()) continue;
      if (!cells.empty()) cells += ", ";
      cells += t.row_axis + " " + t.protocol->rows[r] + " " + t.column_axis + " " +
               t.protocol->columns[c] + " " + cmp.substr(0, cmp.find(':')).substr(4);
    }
  return {text_of(claim, "claim", where), text_of(claim, "paper", where),
          std::to_string(t.agreed) + " of " + std::to_string(t.compared) +
              " paper values inside the central 90 % of our bisections over " +
              std::to_string(t.protocol->packings) + " packings; percentiles: " + cells +
              physics_note(src),
          share_verdict(t.agreed, t.compared),
          "the paper's value inside the central 90 % of our packings' bisections, cell by cell"};
}

SummaryRow fcrit_range_row(const nlohmann::json& claim, const std::string& root,
                           const std::string& where) {
  const Source src = open_source(text_of(claim, "db", where), root, where);
  if (!src.tables.statistical)
    throw InputError(where + ".db", "'" + src.path + "' holds no statistical f_crit sweep");
  const nlohmann::json& range = array_of(claim, "range", where);
  if (range.size() != 2 || !range[0].is_number() || !range[1].is_number())
    throw InputError(where + ".range", "must be [lo, hi] in Hz");
  const double lo = range[0].get<double>(), hi = range[1].get<double>();
  std::map<CellKind, int> kinds;
  double min = INFINITY, max = -INFINITY;
  int inside = 0, finite = 0;
  for (const Matrix& m : src.tables.matrices)
    for (std::size_t r = 0; r < m.rows.size(); ++r)
      for (std::size_t c = 0; c < m.columns.size(); ++c) {
        ++kinds[m.kind[r][c]];
        const std::optional<double>& e = m.stored[r][c].estimate;
        if (m.kind[r][c] != CellKind::estimate || !e) continue;
        ++finite, min = std::min(min, *e), max = std::max(max, *e);
        inside += *e >= lo && *e <= hi ? 1 : 0;
      }
  std::string ours = finite > 0 ? "f_crit " + fixed(min, 0) + " to " + fixed(max, 0) +
                                      " Hz in the " + std::to_string(finite) + " finite cells"
                                : std::string("no finite cell");
  ours += " (" + std::to_string(inside) + " inside " + fixed(lo, 0) + "–" + fixed(hi, 0) +
          " Hz); " + std::to_string(kinds[CellKind::zero]) + " cells 0, " +
          std::to_string(kinds[CellKind::infinite]) + " ∞, " +
          std::to_string(kinds[CellKind::undetermined]) + " undetermined";
  return {text_of(claim, "claim", where), text_of(claim, "paper", where), ours + physics_note(src),
          share_verdict(inside, finite),
          "the median f_crit of every finite cell inside the paper's range"};
}

SummaryRow same_fcrit_row(const nlohmann::json& claim, const std::string& root,
                          const std::string& where) {
  const nlohmann::json& dbs = array_of(claim, "dbs", where);
  std::vector<std::pair<std::string, Source>> sources;
  for (std::size_t i = 0; i < dbs.size(); ++i) {
    const std::string at = where + ".dbs[" + std::to_string(i) + "]";
    sources.emplace_back(text_of(dbs[i], "label", at),
                         open_source(text_of(dbs[i], "db", at), root, at));
    if (!sources.back().second.tables.statistical)
      throw InputError(at + ".db",
                       "'" + sources.back().second.path + "' holds no statistical f_crit sweep");
    // Stored intervals are clipped to [0, f_max]: compared only on one f_max.
    if (sources.back().second.tables.f_max != sources.front().second.tables.f_max)
      throw InputError(at + ".db", "'" + sources.back().second.path +
                                       "' searches to another f_max than the first database");
  }
  if (!claim.contains("resolution") || !claim["resolution"].is_number() ||
      !(claim["resolution"].get<double>() > 0.0))
    throw InputError(where + ".resolution", "required, the widest interval that decides (Hz, > 0)");
  const double resolution = claim["resolution"].get<double>();
  std::vector<int> sides;
  std::string ours;
  const nlohmann::json& cells = array_of(claim, "cells", where);
  for (std::size_t i = 0; i < cells.size(); ++i) {
    const std::string at = where + ".cells[" + std::to_string(i) + "]";
    if (!cells[i].contains("params") || !cells[i]["params"].is_object())
      throw InputError(at + ".params", "required, an object of parameter values");
    std::vector<std::pair<double, double>> intervals;
    bool resolved = true;  // every database's f_crit finite, its interval at most `resolution`
    std::string line = cells[i].contains("label") ? text_of(cells[i], "label", at) + ": " : "";
    for (std::size_t k = 0; k < sources.size(); ++k) {
      const auto& [label, src] = sources[k];
      if (matching(src, cells[i]["params"]).empty()) {  // not run at this setting
        line += (k > 0 ? ", " : "") + label + " –";
        continue;
      }
      const Found f = find_cell(src, cells[i]["params"], at);
      const StoredCell& s = f.m->stored[f.r][f.c];
      line += (k > 0 ? ", " : "") + label + " " + s.f_crit + physics_note(src);
      if (s.ci_lo && s.ci_hi) intervals.emplace_back(*s.ci_lo, *s.ci_hi);
      resolved = resolved && s.kind == CellKind::estimate && s.ci_lo && s.ci_hi &&
                 *s.ci_hi - *s.ci_lo <= resolution;
    }
    bool disjoint = false;
    for (std::size_t a = 0; a < intervals.size(); ++a)
      for (std::size_t b = a + 1; b < intervals.size(); ++b)
        disjoint = disjoint || intervals[a].second < intervals[b].first ||
                   intervals[b].second < intervals[a].first;
    sides.push_back(disjoint ? -1 : resolved && intervals.size() >= 2 ? 1 : 0);
    ours += (ours.empty() ? "" : "; ") + line;
  }
  return {text_of(claim, "claim", where), text_of(claim, "paper", where), ours, verdict_of(sides),
          "no: a pair of settings' 90 % intervals of f_crit disjoint in a cell; yes: none, and "
          "every f_crit finite with an interval at most " +
              format_number(resolution) + " Hz wide; else cannot say"};
}

std::string cell_text(std::string s) {
  for (std::size_t i = s.find('|'); i != std::string::npos; i = s.find('|', i + 2))
    s.replace(i, 1, "\\|");
  return s;
}

}  // namespace

std::vector<SummaryRow> summarise(const std::string& claims_path, const std::string& root) {
  std::ifstream in(claims_path);
  if (!in) throw InputError("CLAIMS", "cannot read '" + claims_path + "'");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const nlohmann::json::parse_error& e) {
    throw InputError("CLAIMS", "'" + claims_path + "' is not JSON: " + e.what());
  }
  const nlohmann::json& claims = array_of(j, "claims", "claims_file");
  std::vector<SummaryRow> rows;
  for (std::size_t i = 0; i < claims.size(); ++i) {
    const std::string where = "claims[" + std::to_string(i) + "]";
    const std::string rule = text_of(claims[i], "rule", where);
    if (rule == "outcome")
      rows.push_back(outcome_row(claims[i], root, where));
    else if (rule == "protocol")
      rows.push_back(protocol_row(claims[i], root, where));
    else if (rule == "fcrit_range")
      rows.push_back(fcrit_range_row(claims[i], root, where));
    else if (rule == "same_fcrit")
      rows.push_back(same_fcrit_row(claims[i], root, where));
    else
      throw InputError(where + ".rule", "must be outcome, protocol, fcrit_range or same_fcrit");
  }
  return rows;
}

std::string summary_markdown(const std::vector<SummaryRow>& rows) {
  std::ostringstream md;
  md << "| claim | paper says | we get (90 % intervals) | agree? (rule) |\n|---|---|---|---|\n";
  for (const SummaryRow& r : rows)
    md << "| " << cell_text(r.claim) << " | " << cell_text(r.paper) << " | " << cell_text(r.ours)
       << " | **" << r.verdict << "** (" << cell_text(r.rule) << ") |\n";
  return md.str();
}

std::string splice_summary(const std::string& text, const std::string& table) {
  const std::string begin = "<!-- summary:begin -->\n", end = "<!-- summary:end -->";
  const std::size_t a = text.find(begin), b = text.find(end);
  if (a == std::string::npos || b == std::string::npos || b < a)
    throw InputError("--into", "no lines '<!-- summary:begin -->' and '<!-- summary:end -->'");
  return text.substr(0, a + begin.size()) + table + text.substr(b);
}

}  // namespace hopperflow::sweeps
