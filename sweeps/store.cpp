// The Store (store.hpp) opening a database: its schema, created or upgraded in place; and what
// a sweep writes into it: the sweep and its cells, every finished run, the settled cells.
#include "sweeps/store.hpp"

#include <sqlite3.h>

#include <chrono>
#include <ctime>
#include <map>
#include <stdexcept>

#include "common/input_error.hpp"
#include "sweeps/run_record.hpp"
#include "sweeps/statement.hpp"

namespace hopperflow::sweeps {
namespace {

using nlohmann::json;

// Schema 1 (no user_version) to 2: runs gain their seed (the scene's, or the cell's seed axis)
// and UNIQUE (cell_id, f, seed); cells gain the statistical columns; fit_curves is new. The
// stored definition of a schema-1 sweep names its method (bisection, the only one then).
const char* const kCellColumnsV2[] = {"method TEXT",      "estimate REAL",     "ci_lo REAL",
                                      "ci_hi REAL",       "p_edge REAL",       "p_edge_lo REAL",
                                      "p_edge_hi REAL",   "n_runs INTEGER",    "n_unstable INTEGER",
                                      "monotonic_p REAL", "design_effect REAL"};

// Schema 5 to 6: the onset model's quantities of a statistical cell (docs/database.md).
const char* const kCellColumnsV6[] = {
    "p0 REAL",           "p0_lo REAL",    "p0_hi REAL",   "p_max REAL",   "p_max_lo REAL",
    "p_max_hi REAL",     "f_on REAL",     "f_on_lo REAL", "f_on_hi REAL", "p_zero REAL",
    "p_infinite REAL",   "p_effect REAL", "rho REAL",     "fit_p REAL",   "onset_gap_lo REAL",
    "onset_gap_hi REAL", "decide TEXT",   "onset TEXT"};

const char* const kSchema = R"sql(
CREATE TABLE IF NOT EXISTS sweep (
  id            INTEGER PRIMARY KEY CHECK (id = 1),
  name          TEXT NOT NULL,
  hash          TEXT NOT NULL,
  definition    TEXT NOT NULL,
  code_version  TEXT NOT NULL,
  created_at    TEXT NOT NULL
);
CREATE TABLE IF NOT EXISTS cells (
  cell_id       INTEGER PRIMARY KEY,
  params        TEXT NOT NULL,
  B             REAL,
  h             REAL,
  status        TEXT NOT NULL DEFAULT 'pending' CHECK (status IN ('pending', 'done')),
  kind          TEXT,
  f_lo          REAL,
  f_hi          REAL,
  f_crit        TEXT,
  slow_f        REAL,
  non_monotonic INTEGER,
  finished_at   TEXT
);
CREATE TABLE IF NOT EXISTS shard (
  id            INTEGER PRIMARY KEY CHECK (id = 1),
  shard_index   INTEGER NOT NULL,
  shard_count   INTEGER NOT NULL CHECK (shard_count > 1 AND shard_index >= 0 AND shard_index < shard_count)
);
CREATE TABLE IF NOT EXISTS merged_shards (
  shard_index   INTEGER NOT NULL,
  shard_count   INTEGER NOT NULL,
  PRIMARY KEY (shard_index, shard_count)
);
CREATE TABLE IF NOT EXISTS fit_curves (
  cell_id       INTEGER NOT NULL REFERENCES cells (cell_id),
  f             REAL NOT NULL,
  p             REAL NOT NULL,
  p_lo          REAL NOT NULL,
  p_hi          REAL NOT NULL,
  PRIMARY KEY (cell_id, f)
);
CREATE TABLE IF NOT EXISTS curves (
  run_id        INTEGER NOT NULL REFERENCES runs (run_id),
  t             REAL NOT NULL,
  fraction      REAL NOT NULL,
  kinetic_energy REAL NOT NULL,
  PRIMARY KEY (run_id, t)
);
)sql";

std::string now_utc() {
  const std::time_t t = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  return buf;
}

}  // namespace

Store::Store(const std::string& path, bool read_only, Journal journal) : path_(path) {
  const int flags = read_only ? SQLITE_OPEN_READONLY : (SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE);
  if (sqlite3_open_v2(path.c_str(), &db_, flags, nullptr) != SQLITE_OK) {
    const std::string msg = db_ ? sqlite3_errmsg(db_) : "out of memory";
    sqlite3_close(db_);
    db_ = nullptr;
    throw InputError("--db", "cannot open '" + path + "': " + msg);
  }
  sqlite3_busy_timeout(db_, 10000);
  try {
    const int version = schema_version();
    if (version > kSchemaVersion)
      throw InputError("--db", "'" + path + "' has database schema " + std::to_string(version) +
                                   ", newer than this hopperflow's " +
                                   std::to_string(kSchemaVersion) + ": use a newer hopperflow");
    const bool old = version < kSchemaVersion && has_table("sweep");
    if (read_only) {
      if (old)
        throw InputError(
            "--db", "'" + path + "' has database schema " + std::to_string(std::max(version, 1)) +
                        " (this hopperflow reads " + std::to_string(kSchemaVersion) +
                        "): run `hopperflow upgrade --db " + path + "` to upgrade it in place");
      return;
    }
    exec(journal == Journal::wal ? "PRAGMA journal_mode=WAL; PRAGMA synchronous=NORMAL;"
                                 : "PRAGMA journal_mode=DELETE; PRAGMA synchronous=FULL;");
    if (old) {
      upgrade(std::max(version, 1));
      upgraded_from_ = std::max(version, 1);
    }
    exec("PRAGMA foreign_keys=ON;");
    exec(kSchema);
    exec(runs_table_sql("runs"));
    if (!has_column("cells", "method"))
      for (const char* column : kCellColumnsV2)
        exec(std::string("ALTER TABLE cells ADD COLUMN ") + column);
    if (!has_column("cells", "p0"))
      for (const char* column : kCellColumnsV6)
        exec(std::string("ALTER TABLE cells ADD COLUMN ") + column);
    exec("PRAGMA user_version = " + std::to_string(kSchemaVersion) + ";");
  } catch (const InputError&) {
    sqlite3_close(db_);
    db_ = nullptr;
    throw;
  } catch (const std::exception& e) {
    sqlite3_close(db_);
    db_ = nullptr;
    throw InputError("--db", "cannot " + std::string(read_only ? "read" : "write") + " '" + path +
                                 "': " + e.what());
  }
}

int Store::schema_version() const {
  Statement st(db_, "PRAGMA user_version");
  return st.step() ? st.integer(0) : 0;
}

void Store::upgrade(int from) {
  exec("PRAGMA foreign_keys=OFF;");
  Transaction tx(db_);
  if (from < 2) {
    upgrade_to_2();  // builds the runs table of the current schema
  } else {
    // The columns of later schemas, at their defaults (a fill's time: unknown, NULL).
    for (const RunColumn& c : run_columns())
      if (!has_column("runs", c.name))
        exec(std::string("ALTER TABLE runs ADD COLUMN ") + c.name + " " + c.sql);
  }
  if (!has_column("cells", "p0"))
    for (const char* column : kCellColumnsV6)  // 5 -> 6
      exec(std::string("ALTER TABLE cells ADD COLUMN ") + column);
  if (from < 5) fill_vibration_measures();
  refit_statistical_cells();
  exec("PRAGMA user_version = " + std::to_string(kSchemaVersion) + ";");
  tx.commit();
}

// Schema 1 -> 2: the statistical columns of the cells, and runs rebuilt with their seed.
void Store::upgrade_to_2() {
  json def = definition();
  if (def.is_object() && def.value("mode", std::string()) == "fcrit") {
    def["fcrit"]["method"] = "bisection";
    Statement d(db_, "UPDATE sweep SET definition = ? WHERE id = 1");
    d.bind(1, def.dump());
    d.step();
  }
  for (const char* column : kCellColumnsV2)
    exec(std::string("ALTER TABLE cells ADD COLUMN ") + column);
  exec(
      "UPDATE cells SET method = 'bisection' WHERE status = 'done' AND kind IN ('zero', 'bracket', "
      "'infinite')");
  exec("UPDATE cells SET method = 'grid' WHERE status = 'done' AND kind = 'grid'");
  // Rebuild runs with the seed (SQLite cannot change a UNIQUE constraint in place).
  exec(runs_table_sql("runs_v2"));
  const long base_seed =
      def.is_object() && def["scene"].is_object() ? def["scene"].value("seed", 1L) : 1L;
  Statement cells(db_, "SELECT cell_id, params FROM cells");
  Statement copy(
      db_,
      "INSERT INTO runs_v2 (run_id, cell_id, f, seed, params, status, diagnostic, flow, "
      "discharged_fraction, t10, t50, t90, max_overlap, N, fill_settled, steps, wall_seconds, "
      "code_version, finished_at) SELECT run_id, cell_id, f, ?, params, status, diagnostic, flow, "
      "discharged_fraction, t10, t50, t90, max_overlap, N, fill_settled, steps, wall_seconds, "
      "code_version, finished_at FROM runs WHERE cell_id = ?");
  while (cells.step()) {
    const json params = json::parse(cells.text(1));
    copy.reset();
    copy.bind(1, params.contains("seed") ? params["seed"].get<long>() : base_seed)
        .bind(2, cells.integer(0));
    copy.step();
  }
  exec("DROP TABLE runs; ALTER TABLE runs_v2 RENAME TO runs;");
}

// Schema 4 -> 5: each run's Gamma, peak surface speed and cycles, from its cell's scene at its f
// and the time it stopped (the last point of its discharge curve, which every run stores).
void Store::fill_vibration_measures() {
  const json def = definition();
  if (!def.is_object()) return;
  std::map<int, dem::Scene> scenes;
  try {
    for (const Cell& c : expand(sweep_from_json(def, path_ + ": stored definition:", ".")))
      scenes[c.index] = c.scene;
  } catch (const InputError& e) {
    throw InputError("--db", "'" + path_ +
                                 "': cannot read its stored definition to derive each run's "
                                 "vibration (Gamma, peak speed, cycles): " +
                                 e.what());
  }
  Statement runs(db_,
                 "SELECT r.run_id, r.cell_id, r.f, (SELECT MAX(t) FROM curves c WHERE c.run_id = "
                 "r.run_id) FROM runs r");
  Statement set(db_, "UPDATE runs SET gamma = ?, peak_speed = ?, cycles = ? WHERE run_id = ?");
  while (runs.step()) {
    const auto it = scenes.find(runs.integer(1));
    if (it == scenes.end()) continue;
    dem::Scene s = it->second;
    s.f = runs.real(2);
    const dem::VibrationMeasures m = dem::vibration_measures(s, runs.opt(3).value_or(s.t_end));
    set.reset();
    set.bind(1, m.gamma).bind(2, m.peak_speed).bind(3, m.cycles);
    set.bind(4, static_cast<long>(sqlite3_column_int64(runs.raw(), 0)));
    set.step();
  }
}

Store::~Store() {
  sqlite3_close(db_);
}

void Store::exec(const std::string& sql) const {
  char* err = nullptr;
  if (sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &err) != SQLITE_OK) {
    const std::string msg = err ? err : "unknown error";
    sqlite3_free(err);
    throw std::runtime_error("sqlite: " + msg);
  }
}

void Store::attach(const SweepSpec& spec, const std::vector<Cell>& cells,
                   const std::string& code_version, const Shard& shard) {
  const std::string existing = hash();
  if (!existing.empty()) {
    if (existing != spec.hash)
      throw InputError("--db", "'" + path_ + "' holds another sweep (hash " + existing +
                                   "; this sweep's is " + spec.hash +
                                   "): use a new database file for a changed definition");
    if (const Shard stored = this->shard(); !(stored == shard)) {
      const std::string held =
          stored.whole() ? std::string("the whole sweep") : "shard " + stored.text();
      const std::string asked =
          shard.whole() ? std::string("the whole sweep") : "shard " + shard.text();
      throw InputError("--shard", "'" + path_ + "' holds " + held + ", not " + asked +
                                      ": use one database file per shard");
    }
    return;
  }
  Transaction tx(db_);
  Statement s(db_, "INSERT INTO sweep VALUES (1, ?, ?, ?, ?, ?)");
  s.bind(1, spec.name)
      .bind(2, spec.hash)
      .bind(3, spec.definition.dump())
      .bind(4, code_version)
      .bind(5, now_utc());
  s.step();
  Statement c(db_, "INSERT INTO cells (cell_id, params, B, h) VALUES (?, ?, ?, ?)");
  for (const Cell& cell : cells) {
    c.reset();
    c.bind(1, cell.index).bind(2, cell.params.dump());
    c.bind(3, cell.scene.B / cell.scene.d_max).bind(4, cell.scene.h / cell.scene.d_max);
    c.step();
  }
  if (!shard.whole()) {
    Statement sh(db_, "INSERT INTO shard VALUES (1, ?, ?)");
    sh.bind(1, shard.index).bind(2, shard.count);
    sh.step();
  }
  tx.commit();
}

void Store::add_run(int cell, double f, std::uint64_t seed, const json& params,
                    const dem::RunResult& r, FlowClass flow, const std::string& code_version) {
  StoredRun run;
  run.cell = cell, run.f = f, run.seed = seed, run.params = params.dump();
  run.status = r.status, run.diagnostic = r.diagnostic, run.flow = flow;
  run.fraction = r.discharged_fraction, run.t10 = r.t10, run.t50 = r.t50, run.t90 = r.t90;
  run.max_overlap = r.max_overlap_ratio, run.N = r.N, run.fill_settled = r.fill_settled;
  run.steps = r.steps, run.wall_seconds = r.wall_seconds, run.code_version = code_version;
  run.finished_at = now_utc(), run.escaped = r.escaped, run.stopped_early = r.stopped_early;
  run.gamma = r.gamma, run.peak_speed = r.peak_speed, run.cycles = r.cycles;
  run.fill_seconds = r.shared_fill_seconds, run.fill_made = r.made_shared_fill;
  Transaction tx(db_);
  Statement s(db_, run_insert_sql().c_str());
  bind_run(s, run);
  s.step();
  if (sqlite3_changes(db_) == 1) {
    const long run_id = static_cast<long>(sqlite3_last_insert_rowid(db_));
    Statement c(db_, "INSERT OR IGNORE INTO curves VALUES (?, ?, ?, ?)");
    for (const dem::CurvePoint& p : r.curve) {
      c.reset();
      c.bind(1, run_id).bind(2, p.t).bind(3, p.fraction).bind(4, p.kinetic_energy);
      c.step();
    }
  }
  tx.commit();
}

void Store::finish_cell(int cell, const FcritResult* fc, double f_max) {
  Statement s(db_,
              "UPDATE cells SET status = 'done', kind = ?, f_lo = ?, f_hi = ?, f_crit = ?, "
              "slow_f = ?, non_monotonic = ?, finished_at = ?, method = ? WHERE cell_id = ?");
  if (fc) {
    const CellKind kind = fc->kind == FcritResult::zero       ? CellKind::zero
                          : fc->kind == FcritResult::infinite ? CellKind::infinite
                                                              : CellKind::bracket;
    s.bind(1, std::string(to_string(kind)));
    s.bind(2, fc->kind == FcritResult::bracket ? std::optional<double>(fc->lo) : std::nullopt);
    s.bind(3, fc->kind == FcritResult::bracket ? std::optional<double>(fc->hi) : std::nullopt);
    s.bind(4, fc->text(f_max)).bind(5, fc->slow_f).bind(6, fc->non_monotonic ? 1 : 0);
    s.bind(8, std::string("bisection"));
  } else {
    s.bind(1, std::string(to_string(CellKind::grid))).bind(2, std::nullopt).bind(3, std::nullopt);
    s.bind(4, std::string("")).bind(5, std::nullopt).bind(6, 0);
    s.bind(8, std::string("grid"));
  }
  s.bind(7, now_utc()).bind(9, cell);
  s.step();
}

void Store::finish_statistical(int cell, const StatisticalResult& r, double f_max) {
  Transaction tx(db_);
  write_statistical(cell, r, f_max);
  tx.commit();
}

void Store::write_statistical(int cell, const StatisticalResult& r, double f_max) {
  Statement s(
      db_,
      "UPDATE cells SET status = 'done', kind = ?, f_crit = ?, slow_f = ?, non_monotonic = ?, "
      "finished_at = ?, method = 'statistical', estimate = ?, ci_lo = ?, ci_hi = ?, p_edge = NULL, "
      "p_edge_lo = NULL, p_edge_hi = NULL, n_runs = ?, n_unstable = ?, monotonic_p = ?, "
      "design_effect = NULL, p0 = ?, p0_lo = ?, p0_hi = ?, p_max = ?, p_max_lo = ?, p_max_hi = ?, "
      "f_on = ?, f_on_lo = ?, f_on_hi = ?, p_zero = ?, p_infinite = ?, p_effect = ?, rho = ?, "
      "fit_p = ?, onset_gap_lo = ?, onset_gap_hi = ?, decide = ?, onset = ? WHERE cell_id = ?");
  const bool data = r.kind != StatisticalResult::no_data;
  auto value = [&](double v) { return data ? std::optional<double>(v) : std::nullopt; };
  // f_crit on [0, f_max]: its atoms at 0 and at infinity are told by p_zero and p_infinite.
  auto clipped = [&](double v) { return value(v == kFcritZero ? 0.0 : std::min(v, f_max)); };
  int i = 0;
  auto bind = [&](const auto& v) { s.bind(++i, v); };
  bind(std::string(to_string(r.kind)));
  bind(r.text(f_max));
  bind(r.slow_f);
  bind(r.non_monotonic ? 1 : 0);
  bind(now_utc());
  for (const double v : {r.f_crit.median, r.f_crit.lo, r.f_crit.hi}) bind(clipped(v));
  bind(r.runs);
  bind(r.unstable);
  bind(value(r.monotonic_p));
  for (const Estimate* e : {&r.p0, &r.p_max, &r.f_on})
    for (const double v : {e->median, e->lo, e->hi}) bind(value(v));
  for (const double v : {r.p_zero, r.p_infinite, r.p_effect, r.rho, r.fit_p}) bind(value(v));
  bind(r.onset_gap ? std::optional<double>(r.onset_gap->first) : std::nullopt);
  bind(r.onset_gap ? std::optional<double>(r.onset_gap->second) : std::nullopt);
  bind(r.decide);
  bind(r.onset_text(f_max));
  bind(cell);
  s.step();
  Statement del(db_, "DELETE FROM fit_curves WHERE cell_id = ?");
  del.bind(1, cell);
  del.step();
  Statement c(db_, "INSERT OR REPLACE INTO fit_curves VALUES (?, ?, ?, ?, ?)");
  for (const CurvePointP& p : r.curve) {
    c.reset();
    c.bind(1, cell).bind(2, p.f).bind(3, p.p).bind(4, p.lo).bind(5, p.hi);
    c.step();
  }
}

// Schema 5 -> 6 and 6 -> 7: every settled statistical cell fitted again, by the onset model, to
// the runs it holds (whichever search chose them), so that its table states what this method
// says of them.
void Store::refit_statistical_cells() {
  const json def = definition();
  if (!def.is_object() || def.value("mode", std::string()) != "fcrit" ||
      def["fcrit"].value("method", std::string()) != "statistical")
    return;
  SweepSpec spec;
  std::map<int, Cell> cells;
  try {
    spec = sweep_from_json(def, path_ + ": stored definition:", ".");
    for (Cell& c : expand(spec)) cells[c.index] = std::move(c);
  } catch (const InputError& e) {
    throw InputError("--db", "'" + path_ +
                                 "': cannot read its stored definition to fit its statistical "
                                 "cells again: " +
                                 e.what());
  }
  std::map<int, std::vector<RunOutcome>> runs;
  Statement st(db_,
               "SELECT r.cell_id, r.f, r.seed, r.status, r.flow, r.t90 FROM runs r JOIN cells c "
               "ON c.cell_id = r.cell_id WHERE c.status = 'done' AND c.method = 'statistical'");
  while (st.step()) {
    const auto it = cells.find(st.integer(0));
    if (it == cells.end()) continue;
    const dem::Scene& scene = it->second.scene;
    RunOutcome o;
    o.request.f = st.real(1);
    o.request.replicate =
        static_cast<int>(sqlite3_column_int64(st.raw(), 2) - static_cast<long>(scene.seed));
    o.unstable = st.text(3) != dem::to_string(dem::RunStatus::ok);
    o.total = st.text(4) == to_string(FlowClass::total);
    if (const auto t90 = st.opt(5); t90 && o.total) o.t90 = *t90 - scene.t_vib;
    runs[st.integer(0)].push_back(o);
  }
  for (const auto& [cell, outcomes] : runs)
    write_statistical(cell,
                      evaluate_runs(outcomes, spec.statistical, spec.fcrit.f_max,
                                    spec.fcrit.tolerance, spec.fcrit.slow_factor),
                      spec.fcrit.f_max);
}

}  // namespace hopperflow::sweeps
