#include "sweeps/merge.hpp"

#include <filesystem>
#include <map>
#include <set>
#include <variant>

#include "common/format.hpp"
#include "common/input_error.hpp"
#include "sweeps/statement.hpp"
#include "sweeps/store.hpp"

namespace hopperflow::sweeps {
namespace {

// One SQLite value, as read.
using Value = std::variant<std::monostate, long long, double, std::string>;

struct Row {
  std::map<std::string, Value> col;
  const Value& at(const std::string& name) const { return col.at(name); }
};

struct StoredCurvePoint {  // a curves row, every column
  double t, fraction, kinetic_energy;
};

struct Run {
  Row row;
  std::vector<StoredCurvePoint> curve;
};

// The json member's default constructor is noexcept (so is this struct's) but delegates to
// basic_json(value_t), whose JSON_THROW for an impossible case bugprone-exception-escape follows:
// a false positive, which nlohmann marks on its own constructor the same way.
// NOLINTNEXTLINE(bugprone-exception-escape): nlohmann::json's default constructor, see above
struct Source {
  std::string path;
  std::string hash;
  nlohmann::json definition;
  std::string code_version;
  Shard shard;
  std::map<int, Row> cells;                   // by cell_id
  std::map<int, std::vector<FitPoint>> fits;  // statistical cells: the fitted P(total | f)
  std::vector<Run> runs;
};

// The columns that carry a run's physics: two stored runs of one (cell, f) must agree on these.
// Wall time, code version and timestamps may differ between identical reruns.
const std::vector<std::string> kRunResult{
    "params",       "status", "diagnostic", "flow",          "discharged_fraction",
    "t10",          "t50",    "t90",        "max_overlap",   "N",
    "fill_settled", "steps",  "escaped",    "stopped_early", "gamma",
    "peak_speed",   "cycles"};
const std::vector<std::string> kCellResult{
    "kind",      "f_lo",         "f_hi",         "f_crit",      "slow_f",        "non_monotonic",
    "method",    "estimate",     "ci_lo",        "ci_hi",       "p_edge",        "p_edge_lo",
    "p_edge_hi", "n_runs",       "n_unstable",   "monotonic_p", "design_effect", "p0",
    "p0_lo",     "p0_hi",        "p_max",        "p_max_lo",    "p_max_hi",      "f_on",
    "f_on_lo",   "f_on_hi",      "p_zero",       "p_infinite",  "p_effect",      "rho",
    "fit_p",     "onset_gap_lo", "onset_gap_hi", "decide",      "onset"};

Value column(const Statement& st, int c) {
  switch (sqlite3_column_type(st.raw(), c)) {
    case SQLITE_INTEGER:
      return static_cast<long long>(sqlite3_column_int64(st.raw(), c));
    case SQLITE_FLOAT:
      return st.real(c);
    case SQLITE_NULL:
      return std::monostate{};
    default:
      return st.text(c);
  }
}

void bind(Statement& st, int i, const Value& v) {
  sqlite3_stmt* s = st.raw();
  int rc = SQLITE_OK;
  if (std::holds_alternative<std::monostate>(v))
    rc = sqlite3_bind_null(s, i);
  else if (const auto* n = std::get_if<long long>(&v))
    rc = sqlite3_bind_int64(s, i, *n);
  else if (const auto* d = std::get_if<double>(&v))
    rc = sqlite3_bind_double(s, i, *d);
  else
    rc = sqlite3_bind_text(s, i, std::get<std::string>(v).c_str(), -1, SQLITE_TRANSIENT);
  if (rc != SQLITE_OK) throw std::runtime_error("sqlite: cannot bind a value");
}

std::string show(const Value& v) {
  if (std::holds_alternative<std::monostate>(v)) return "null";
  if (const auto* n = std::get_if<long long>(&v)) return std::to_string(*n);
  if (const auto* d = std::get_if<double>(&v)) return format_number(*d);
  return "'" + std::get<std::string>(v) + "'";
}

std::vector<Row> read_rows(sqlite3* db, const std::string& sql) {
  Statement st(db, sql.c_str());
  std::vector<Row> out;
  const int n = sqlite3_column_count(st.raw());
  while (st.step()) {
    Row r;
    for (int c = 0; c < n; ++c) r.col[sqlite3_column_name(st.raw(), c)] = column(st, c);
    out.push_back(std::move(r));
  }
  return out;
}

Source read_source(const std::string& path) {
  if (!std::filesystem::is_regular_file(path))
    throw InputError("SHARD", "no database '" + path + "'");
  const Store store(path, true);
  Source s;
  s.path = path;
  try {
    s.definition = store.definition();
  } catch (const std::exception& e) {
    throw InputError("SHARD",
                     "'" + path + "' is not a hopperflow sweep database (" + e.what() + ")");
  }
  if (s.definition.is_null()) throw InputError("SHARD", "'" + path + "' holds no sweep");
  s.hash = store.hash();
  s.code_version = store.code_version();
  s.shard = store.shard();
  for (Row& r : read_rows(store.handle(), "SELECT * FROM cells ORDER BY cell_id"))
    s.cells.emplace(static_cast<int>(std::get<long long>(r.at("cell_id"))), std::move(r));
  for (const auto& [id, row] : s.cells)
    if (std::get<std::string>(row.at("status")) == "done") s.fits[id] = store.fit_curve(id);
  Statement curve(store.handle(),
                  "SELECT t, fraction, kinetic_energy FROM curves WHERE run_id = ? ORDER BY t");
  for (Row& r : read_rows(store.handle(), "SELECT * FROM runs ORDER BY run_id")) {
    Run run;
    curve.reset();
    curve.bind(1, static_cast<long>(std::get<long long>(r.at("run_id"))));
    while (curve.step()) run.curve.push_back({curve.real(0), curve.real(1), curve.real(2)});
    r.col.erase("run_id");
    run.row = std::move(r);
    s.runs.push_back(std::move(run));
  }
  return s;
}

// The first column in which two rows differ, or empty.
std::string difference(const Row& a, const Row& b, const std::vector<std::string>& columns) {
  for (const std::string& c : columns)
    if (a.at(c) != b.at(c)) return c;
  return {};
}

struct Key {
  int cell;
  double f;
  long long seed;
  auto operator<=>(const Key&) const = default;
};

Key key_of(const Row& r) {
  return {static_cast<int>(std::get<long long>(r.at("cell_id"))), std::get<double>(r.at("f")),
          std::get<long long>(r.at("seed"))};
}

// What the target holds, or will once merged, with the database each row comes from.
struct Held {
  std::map<Key, std::pair<std::string, Row>> runs;
  std::map<int, std::pair<std::string, Row>> settled;  // the settled cells
};

// What the merge writes: the runs and the settled cells that no database before held.
struct Plan {
  std::vector<const Run*> to_add;
  std::vector<const Row*> to_settle;
  int runs_present = 0;  // identical runs already held
};

// Every source, read whole; refused if one is the target or belongs to another sweep.
std::vector<Source> read_sources(const std::string& into, const std::vector<std::string>& paths) {
  std::vector<Source> sources;
  for (const std::string& p : paths) {
    sources.push_back(read_source(p));
    if (std::filesystem::exists(into) && std::filesystem::equivalent(p, into))
      throw InputError("SHARD", "'" + p + "' is the target of the merge itself");
    const Source& s = sources.back();
    if (s.hash != sources.front().hash)
      throw InputError("SHARD", "'" + s.path + "' belongs to another sweep (hash " + s.hash +
                                    "; '" + sources.front().path + "' has " + sources.front().hash +
                                    "); nothing was merged");
  }
  return sources;
}

// The runs and settled cells of an existing target into `held`, once it is known to hold the
// sources' sweep and to be no shard itself. False when the target is new (missing, or an empty
// file).
bool read_target(const std::string& into, const Source& first, Held& held) {
  if (!std::filesystem::exists(into)) return false;
  const Store target(into, true);
  const std::string h = target.hash();
  if (h.empty()) return false;  // an empty file: treated as new
  if (h != first.hash)
    throw InputError("--into", "'" + into + "' holds another sweep (hash " + h +
                                   "; the shards' is " + first.hash + "); nothing was merged");
  if (!target.shard().whole())
    throw InputError("--into", "'" + into + "' is shard " + target.shard().text() +
                                   " itself; merge into a new file or a whole-sweep database");
  for (Row& r : read_rows(target.handle(), "SELECT * FROM runs")) {
    const Key k = key_of(r);
    held.runs.emplace(k, std::make_pair(into, std::move(r)));
  }
  for (Row& r : read_rows(target.handle(), "SELECT * FROM cells WHERE status = 'done'")) {
    const int id = static_cast<int>(std::get<long long>(r.at("cell_id")));
    held.settled.emplace(id, std::make_pair(into, std::move(r)));
  }
  return true;
}

// The sweep of the stored definition as this hopperflow reads it, refused if it hashes otherwise.
SweepSpec stored_spec(const Source& first, const std::string& into) {
  SweepSpec spec = sweep_from_json(first.definition, into, ".");
  if (spec.hash != first.hash)
    throw InputError("SHARD",
                     "the stored definition of '" + first.path + "' hashes to " + spec.hash +
                         " under this hopperflow, not to its recorded " + first.hash +
                         " (an older hopperflow made it): rerun its sweep with this one to merge");
  return spec;
}

// Adds what one source brings to the plan (and to what is held): its settled cells, then its
// runs. A cell or run held already must agree on every result column, else the merge is refused.
void plan_source(const Source& s, int cell_count, Held& held, Plan& plan) {
  for (const auto& [id, row] : s.cells) {
    if (id < 0 || id >= cell_count)
      throw InputError("SHARD", "'" + s.path + "' has cell " + std::to_string(id) +
                                    ", which the sweep does not");
    if (std::get<std::string>(row.at("status")) != "done") continue;
    const auto [it, fresh] = held.settled.emplace(id, std::make_pair(s.path, row));
    if (fresh) {
      plan.to_settle.push_back(&row);
    } else if (const std::string c = difference(it->second.second, row, kCellResult); !c.empty()) {
      throw InputError("SHARD", "conflict in cell " + std::to_string(id) + ": '" +
                                    it->second.first + "' has " + c + " = " +
                                    show(it->second.second.at(c)) + ", '" + s.path + "' has " +
                                    show(row.at(c)) + "; nothing was merged");
    }
  }
  for (const Run& run : s.runs) {
    const Key k = key_of(run.row);
    const auto [it, fresh] = held.runs.emplace(k, std::make_pair(s.path, run.row));
    if (fresh) {
      plan.to_add.push_back(&run);
      continue;
    }
    if (const std::string c = difference(it->second.second, run.row, kRunResult); !c.empty())
      throw InputError("SHARD", "conflict in cell " + std::to_string(k.cell) +
                                    " at f = " + format_number(k.f) + " Hz, seed " +
                                    std::to_string(k.seed) + ": '" + it->second.first + "' has " +
                                    c + " = " + show(it->second.second.at(c)) + ", '" + s.path +
                                    "' has " + show(run.row.at(c)) + "; nothing was merged");
    ++plan.runs_present;
  }
}

// The new runs, every column as stored in its source (but run_id), each with its curve.
void insert_runs(sqlite3* db, const std::vector<const Run*>& to_add) {
  if (to_add.empty()) return;
  std::string columns, marks;
  for (const auto& [name, value] : to_add.front()->row.col) {
    columns += (columns.empty() ? "" : ", ") + name;
    marks += marks.empty() ? "?" : ", ?";
  }
  const std::string sql = "INSERT INTO runs (" + columns + ") VALUES (" + marks + ")";
  Statement ins(db, sql.c_str());
  Statement cur(db, "INSERT INTO curves VALUES (?, ?, ?, ?)");
  for (const Run* run : to_add) {
    ins.reset();
    int i = 1;
    for (const auto& [name, value] : run->row.col) bind(ins, i++, value);
    ins.step();
    const long run_id = static_cast<long>(sqlite3_last_insert_rowid(db));
    for (const StoredCurvePoint& p : run->curve) {
      cur.reset();
      cur.bind(1, run_id).bind(2, p.t).bind(3, p.fraction).bind(4, p.kinetic_energy);
      cur.step();
    }
  }
}

// The fitted curve of settled cell `id` in the source that `row` comes from; null if none.
const std::vector<FitPoint>* fit_of(const std::vector<Source>& sources, int id, const Row* row) {
  for (const Source& src : sources) {
    const auto c = src.cells.find(id);
    if (c == src.cells.end() || &c->second != row) continue;  // not the source of this row
    const auto f = src.fits.find(id);
    return f == src.fits.end() ? nullptr : &f->second;
  }
  return nullptr;
}

// The newly settled cells: their results, and the fitted curves of statistical ones.
void settle_cells(sqlite3* db, const std::vector<const Row*>& to_settle,
                  const std::vector<Source>& sources) {
  std::string set = "status = 'done'";
  for (const std::string& c : kCellResult) set += ", " + c + " = ?";
  Statement upd(db, ("UPDATE cells SET " + set + ", finished_at = ? WHERE cell_id = ?").c_str());
  Statement fit(db, "INSERT OR REPLACE INTO fit_curves VALUES (?, ?, ?, ?, ?)");
  for (const Row* row : to_settle) {
    upd.reset();
    int i = 1;
    for (const std::string& c : kCellResult) bind(upd, i++, row->at(c));
    bind(upd, i++, row->at("finished_at"));
    bind(upd, i, row->at("cell_id"));
    upd.step();
    const int id = static_cast<int>(std::get<long long>(row->at("cell_id")));
    if (const std::vector<FitPoint>* points = fit_of(sources, id, row))
      for (const FitPoint& p : *points) {
        fit.reset();
        fit.bind(1, id).bind(2, p.f).bind(3, p.p).bind(4, p.lo).bind(5, p.hi);
        fit.step();
      }
  }
}

// Which shards went into the target (merged_shards).
void log_shards(sqlite3* db, const std::vector<Source>& sources) {
  Statement log(db, "INSERT OR IGNORE INTO merged_shards VALUES (?, ?)");
  for (const Source& s : sources) {
    log.reset();
    log.bind(1, s.shard.index).bind(2, s.shard.count);
    log.step();
  }
}

}  // namespace

MergeSummary merge_databases(const std::string& into, const std::vector<std::string>& paths) {
  if (paths.empty()) throw InputError("SHARD", "give at least one database to merge");
  // 1. Read and check everything before the target is touched.
  const std::vector<Source> sources = read_sources(into, paths);
  const Source& first = sources.front();
  Held held;  // what the target will hold, and from where
  const bool created = !read_target(into, first, held);
  const SweepSpec spec = stored_spec(first, into);
  const std::vector<Cell> cells = expand(spec);
  Plan plan;
  for (const Source& s : sources) plan_source(s, static_cast<int>(cells.size()), held, plan);

  MergeSummary summary;
  summary.sources = static_cast<int>(sources.size());
  summary.created = created;
  summary.runs_present = plan.runs_present;
  // 2. Write, in one transaction.
  try {
    Store target(into, false, Journal::rollback);
    if (created) target.attach(spec, cells, first.code_version);
    sqlite3* db = target.handle();
    {
      Transaction tx(db);
      insert_runs(db, plan.to_add);
      settle_cells(db, plan.to_settle, sources);
      log_shards(db, sources);
      tx.commit();
    }
    for (const StoredCell& c : target.cells()) summary.cells_done += c.done ? 1 : 0;
    summary.cells_total = static_cast<int>(cells.size());
  } catch (...) {
    if (created)
      for (const char* ext : {"", "-wal", "-shm"}) std::filesystem::remove(into + ext);
    throw;
  }
  summary.runs_added = static_cast<int>(plan.to_add.size());
  summary.cells_settled = static_cast<int>(plan.to_settle.size());
  return summary;
}

}  // namespace hopperflow::sweeps
