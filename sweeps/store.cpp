#include "sweeps/store.hpp"

#include <sqlite3.h>

#include <chrono>
#include <ctime>
#include <stdexcept>

#include "common/input_error.hpp"
#include "sweeps/statement.hpp"

namespace hopperflow::sweeps {
namespace {

using nlohmann::json;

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
CREATE TABLE IF NOT EXISTS runs (
  run_id        INTEGER PRIMARY KEY,
  cell_id       INTEGER NOT NULL REFERENCES cells (cell_id),
  f             REAL NOT NULL,
  params        TEXT NOT NULL,
  status        TEXT NOT NULL,
  diagnostic    TEXT,
  flow          TEXT NOT NULL,
  discharged_fraction REAL NOT NULL,
  t10           REAL,
  t50           REAL,
  t90           REAL,
  max_overlap   REAL NOT NULL,
  N             INTEGER NOT NULL,
  fill_settled  INTEGER NOT NULL,
  steps         INTEGER NOT NULL,
  wall_seconds  REAL NOT NULL,
  code_version  TEXT NOT NULL,
  finished_at   TEXT NOT NULL,
  UNIQUE (cell_id, f)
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
  if (read_only) return;
  try {
    exec(journal == Journal::wal ? "PRAGMA journal_mode=WAL; PRAGMA synchronous=NORMAL;"
                                 : "PRAGMA journal_mode=DELETE; PRAGMA synchronous=FULL;");
    exec("PRAGMA foreign_keys=ON;");
    exec(kSchema);
  } catch (const std::runtime_error& e) {
    sqlite3_close(db_);
    db_ = nullptr;
    throw InputError("--db", "cannot write '" + path + "': " + e.what());
  }
}

Store::~Store() { sqlite3_close(db_); }

void Store::exec(const std::string& sql) const {
  char* err = nullptr;
  if (sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &err) != SQLITE_OK) {
    const std::string msg = err ? err : "unknown error";
    sqlite3_free(err);
    throw std::runtime_error("sqlite: " + msg);
  }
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

std::string Store::hash() const {
  if (!has_table("sweep")) return "";
  Statement st(db_, "SELECT hash FROM sweep WHERE id = 1");
  return st.step() ? st.text(0) : "";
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
  Statement st(db_, "SELECT shard_index, shard_count FROM merged_shards ORDER BY shard_count, shard_index");
  while (st.step()) out.push_back({st.integer(0), st.integer(1)});
  return out;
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
      const std::string held = stored.whole() ? std::string("the whole sweep") : "shard " + stored.text();
      const std::string asked = shard.whole() ? std::string("the whole sweep") : "shard " + shard.text();
      throw InputError("--shard", "'" + path_ + "' holds " + held + ", not " + asked +
                                      ": use one database file per shard");
    }
    return;
  }
  exec("BEGIN IMMEDIATE");
  try {
    Statement s(db_, "INSERT INTO sweep VALUES (1, ?, ?, ?, ?, ?)");
    s.bind(1, spec.name).bind(2, spec.hash).bind(3, spec.definition.dump()).bind(4, code_version).bind(5, now_utc());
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
    exec("COMMIT");
  } catch (...) {
    if (!sqlite3_get_autocommit(db_)) sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
    throw;
  }
}

std::vector<StoredCell> Store::cells() const {
  std::vector<StoredCell> out;
  Statement st(db_, "SELECT cell_id, params, status, f_crit, kind, f_lo, f_hi, slow_f, non_monotonic "
                    "FROM cells ORDER BY cell_id");
  while (st.step()) {
    StoredCell c;
    c.cell = st.integer(0);
    c.params = json::parse(st.text(1));
    c.done = st.text(2) == "done";
    c.f_crit = st.text(3);
    c.kind = st.text(4);
    c.lo = st.opt(5);
    c.hi = st.opt(6);
    c.slow_f = st.opt(7);
    c.non_monotonic = st.integer(8) != 0;
    out.push_back(std::move(c));
  }
  return out;
}

namespace {
StoredRun read_run(const Statement& st) {
  StoredRun r;
  r.cell = st.integer(0);
  r.f = st.real(1);
  r.fraction = st.real(2);
  r.t50 = st.opt(3);
  r.t90 = st.opt(4);
  r.status = st.text(5);
  r.flow = st.text(6);
  r.max_overlap = st.real(7);
  r.wall_seconds = st.real(8);
  return r;
}
constexpr const char* kRunColumns =
    "SELECT cell_id, f, discharged_fraction, t50, t90, status, flow, max_overlap, wall_seconds FROM runs";
}  // namespace

std::vector<StoredRun> Store::runs() const {
  std::vector<StoredRun> out;
  Statement st(db_, (std::string(kRunColumns) + " ORDER BY cell_id, f").c_str());
  while (st.step()) out.push_back(read_run(st));
  return out;
}

std::optional<StoredRun> Store::find_run(int cell, double f) const {
  Statement st(db_, (std::string(kRunColumns) + " WHERE cell_id = ? AND f = ?").c_str());
  st.bind(1, cell).bind(2, f);
  if (st.step()) return read_run(st);
  return std::nullopt;
}

void Store::add_run(int cell, double f, const json& params, const dem::RunResult& r, FlowClass flow,
                    const std::string& code_version) {
  exec("BEGIN IMMEDIATE");
  try {
    Statement s(db_,
                "INSERT OR IGNORE INTO runs (cell_id, f, params, status, diagnostic, flow, "
                "discharged_fraction, t10, t50, t90, max_overlap, N, fill_settled, steps, "
                "wall_seconds, code_version, finished_at) "
                "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
    s.bind(1, cell).bind(2, f).bind(3, params.dump()).bind(4, r.status).bind(5, r.diagnostic);
    s.bind(6, std::string(to_string(flow))).bind(7, r.discharged_fraction);
    s.bind(8, r.t10).bind(9, r.t50).bind(10, r.t90).bind(11, r.max_overlap_ratio);
    s.bind(12, r.N).bind(13, r.fill_settled ? 1 : 0).bind(14, r.steps).bind(15, r.wall_seconds);
    s.bind(16, code_version).bind(17, now_utc());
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
    exec("COMMIT");
  } catch (...) {
    if (!sqlite3_get_autocommit(db_)) sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
    throw;
  }
}

void Store::finish_cell(int cell, const FcritResult* fc, double f_max) {
  Statement s(db_,
              "UPDATE cells SET status = 'done', kind = ?, f_lo = ?, f_hi = ?, f_crit = ?, "
              "slow_f = ?, non_monotonic = ?, finished_at = ? WHERE cell_id = ?");
  if (fc) {
    const char* kind = fc->kind == FcritResult::zero ? "zero"
                       : fc->kind == FcritResult::infinite ? "infinite" : "bracket";
    s.bind(1, std::string(kind));
    s.bind(2, fc->kind == FcritResult::bracket ? std::optional<double>(fc->lo) : std::nullopt);
    s.bind(3, fc->kind == FcritResult::bracket ? std::optional<double>(fc->hi) : std::nullopt);
    s.bind(4, fc->text(f_max)).bind(5, fc->slow_f).bind(6, fc->non_monotonic ? 1 : 0);
  } else {
    s.bind(1, std::string("grid")).bind(2, std::nullopt).bind(3, std::nullopt);
    s.bind(4, std::string("")).bind(5, std::nullopt).bind(6, 0);
  }
  s.bind(7, now_utc()).bind(8, cell);
  s.step();
}

}  // namespace hopperflow::sweeps
