// The Store's reads (store.hpp): the stored sweep, its hash and shard, the cells, the runs, the
// fitted and the discharge curves; and the cell kinds as the database stores them.
#include <sqlite3.h>

#include "common/input_error.hpp"
#include "sweeps/run_record.hpp"
#include "sweeps/statement.hpp"
#include "sweeps/store.hpp"

namespace hopperflow::sweeps {
namespace {
using nlohmann::json;
}  // namespace

std::string stored_sweep_hash(const std::string& path) {
  sqlite3* db = nullptr;
  std::string hash;
  if (sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr) == SQLITE_OK) {
    sqlite3_stmt* st = nullptr;
    if (sqlite3_prepare_v2(db, "SELECT hash FROM sweep WHERE id = 1", -1, &st, nullptr) ==
            SQLITE_OK &&
        sqlite3_step(st) == SQLITE_ROW && sqlite3_column_text(st, 0))
      hash = reinterpret_cast<const char*>(sqlite3_column_text(st, 0));
    sqlite3_finalize(st);
  }
  sqlite3_close(db);
  return hash;
}

json Store::definition() const {
  if (!has_table("sweep")) return json();
  Statement st(db_, "SELECT definition FROM sweep WHERE id = 1");
  return st.step() ? json::parse(st.text(0)) : json();
}

std::string Store::code_version() const {
  if (!has_table("sweep")) return "";
  Statement st(db_, "SELECT code_version FROM sweep WHERE id = 1");
  return st.step() ? st.text(0) : "";
}

const char* to_string(CellKind kind) {
  switch (kind) {
    case CellKind::none:
      return "";
    case CellKind::pending:
      return "pending";
    case CellKind::zero:
      return "zero";
    case CellKind::bracket:
      return "bracket";
    case CellKind::estimate:
      return "estimate";
    case CellKind::infinite:
      return "infinite";
    case CellKind::no_data:
      return "no_data";
    case CellKind::undetermined:
      return "undetermined";
    case CellKind::grid:
      return "grid";
    case CellKind::probability:
      return "probability";
  }
  return "?";
}

CellKind cell_kind_from(const std::string& text) {
  for (const CellKind k : {CellKind::none, CellKind::pending, CellKind::zero, CellKind::bracket,
                           CellKind::estimate, CellKind::infinite, CellKind::no_data,
                           CellKind::undetermined, CellKind::grid, CellKind::probability})
    if (text == to_string(k)) return k;
  throw InputError("--db", "a cell of kind '" + text + "', which this hopperflow does not know");
}

std::string Store::created_at() const {
  if (!has_table("sweep")) return "";
  Statement st(db_, "SELECT created_at FROM sweep WHERE id = 1");
  return st.step() ? st.text(0) : "";
}

std::string Store::hash() const {
  if (!has_table("sweep")) return "";
  Statement st(db_, "SELECT hash FROM sweep WHERE id = 1");
  return st.step() ? st.text(0) : "";
}

bool Store::has_column(const std::string& table, const std::string& column) const {
  Statement st(db_, "SELECT 1 FROM pragma_table_info(?) WHERE name = ?");
  st.bind(1, table).bind(2, column);
  return st.step();
}

bool Store::has_table(const std::string& name) const {
  Statement st(db_, "SELECT 1 FROM sqlite_master WHERE type = 'table' AND name = ?");
  st.bind(1, name);
  return st.step();
}

Shard Store::shard() const {
  if (!has_table("shard")) return {};
  Statement st(db_, "SELECT shard_index, shard_count FROM shard WHERE id = 1");
  return st.step() ? Shard{st.integer(0), st.integer(1)} : Shard{};
}

std::vector<Shard> Store::merged_shards() const {
  std::vector<Shard> out;
  if (!has_table("merged_shards")) return out;
  Statement st(
      db_, "SELECT shard_index, shard_count FROM merged_shards ORDER BY shard_count, shard_index");
  while (st.step()) out.push_back({st.integer(0), st.integer(1)});
  return out;
}

std::vector<StoredCell> Store::cells() const {
  std::vector<StoredCell> out;
  Statement st(db_,
               "SELECT cell_id, params, status, f_crit, kind, f_lo, f_hi, slow_f, non_monotonic, "
               "method, estimate, ci_lo, ci_hi, p_edge, p_edge_lo, p_edge_hi, n_runs, n_unstable, "
               "monotonic_p, design_effect, p0, p0_lo, p0_hi, p_max, p_max_lo, p_max_hi, f_on, "
               "f_on_lo, f_on_hi, p_zero, p_infinite, p_effect, rho, fit_p, onset_gap_lo, "
               "onset_gap_hi, decide, onset FROM cells ORDER BY cell_id");
  while (st.step()) {
    StoredCell c;
    c.cell = st.integer(0);
    c.params = json::parse(st.text(1));
    c.done = st.text(2) == "done";
    c.f_crit = st.text(3);
    c.kind = cell_kind_from(st.text(4));
    c.lo = st.opt(5);
    c.hi = st.opt(6);
    c.slow_f = st.opt(7);
    c.non_monotonic = st.integer(8) != 0;
    c.method = st.text(9);
    c.estimate = st.opt(10);
    c.ci_lo = st.opt(11);
    c.ci_hi = st.opt(12);
    c.p_edge = st.opt(13);
    c.p_edge_lo = st.opt(14);
    c.p_edge_hi = st.opt(15);
    c.runs = st.integer(16);
    c.unstable = st.integer(17);
    c.monotonic_p = st.opt(18);
    c.design_effect = st.opt(19);
    auto estimate = [&](int i) -> std::optional<Estimate> {
      if (!st.opt(i)) return std::nullopt;
      return Estimate{*st.opt(i), *st.opt(i + 1), *st.opt(i + 2)};
    };
    c.p0 = estimate(20), c.p_max = estimate(23), c.f_on = estimate(26);
    c.p_zero = st.opt(29), c.p_infinite = st.opt(30), c.p_effect = st.opt(31);
    c.rho = st.opt(32), c.fit_p = st.opt(33);
    if (st.opt(34) && st.opt(35)) c.onset_gap = std::make_pair(*st.opt(34), *st.opt(35));
    c.decide = st.text(36);
    c.onset = st.text(37);
    out.push_back(std::move(c));
  }
  return out;
}

std::vector<FitPoint> Store::fit_curve(int cell) const {
  std::vector<FitPoint> out;
  Statement st(db_, "SELECT f, p, p_lo, p_hi FROM fit_curves WHERE cell_id = ? ORDER BY f");
  st.bind(1, cell);
  while (st.step()) out.push_back({st.real(0), st.real(1), st.real(2), st.real(3)});
  return out;
}

std::map<long, std::vector<CurvePoint>> Store::curves(std::size_t max_points) const {
  std::map<long, std::vector<CurvePoint>> all;
  Statement st(db_, "SELECT run_id, t, fraction FROM curves ORDER BY run_id, t");
  while (st.step())
    all[static_cast<long>(sqlite3_column_int64(st.raw(), 0))].push_back({st.real(1), st.real(2)});
  if (max_points < 2) max_points = 2;
  for (auto& [id, points] : all) {
    if (points.size() <= max_points) continue;
    std::vector<CurvePoint> thin;
    thin.reserve(max_points);
    const std::size_t last = points.size() - 1;
    for (std::size_t k = 0; k < max_points; ++k)
      thin.push_back(points[k * last / (max_points - 1)]);
    points = std::move(thin);
  }
  return all;
}

std::vector<CurvePoint> Store::curve(long run_id) const {
  std::vector<CurvePoint> points;
  Statement st(db_, "SELECT t, fraction FROM curves WHERE run_id = ? ORDER BY t");
  st.bind(1, run_id);
  while (st.step()) points.push_back({st.real(0), st.real(1)});
  return points;
}

double batch_seconds(const std::vector<StoredRun>& runs) {
  double seconds = 0.0;
  for (const StoredRun& r : runs) {
    const double fill = r.fill_seconds.value_or(0.0);
    seconds += r.wall_seconds - fill + (r.fill_made ? fill : 0.0);
  }
  return seconds;
}

std::vector<StoredRun> Store::runs() const {
  std::vector<StoredRun> out;
  Statement st(db_, (run_select_sql() + " ORDER BY cell_id, f, seed").c_str());
  while (st.step()) out.push_back(read_run(st));
  return out;
}

std::optional<StoredRun> Store::find_run(int cell, double f, std::uint64_t seed) const {
  Statement st(db_, (run_select_sql() + " WHERE cell_id = ? AND f = ? AND seed = ?").c_str());
  st.bind(1, cell).bind(2, f).bind(3, static_cast<long>(seed));
  if (st.step()) return read_run(st);
  return std::nullopt;
}

}  // namespace hopperflow::sweeps
