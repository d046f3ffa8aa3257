// The SQLite record of a sweep (docs/database.md): the definition and its hash, the cells, every
// run with its parameters and results, the discharge curves, and each cell's f_crit. WAL
// journal; every finished run is committed in its own transaction, so a killed batch loses only
// the runs in flight and a restart redoes only those.
#pragma once

#include <map>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "dem/run_result.hpp"
#include "sweeps/bisection.hpp"
#include "sweeps/shard.hpp"
#include "sweeps/statistical.hpp"
#include "sweeps/sweep_spec.hpp"

struct sqlite3;

namespace hopperflow::sweeps {

// A row of the runs table, every column (run_columns() in sweeps/run_record.cpp lists them).
struct StoredRun {
  long run_id = 0;
  int cell = 0;
  double f = 0.0;
  std::uint64_t seed = 1;
  std::string params;  // the cell's parameters with this f, JSON
  dem::RunStatus status = dem::RunStatus::ok;
  std::string diagnostic;  // what went wrong, when status is not ok
  FlowClass flow = FlowClass::none;
  double fraction = 0.0;
  std::optional<double> t10, t50, t90;  // s
  double max_overlap = 0.0;
  int N = 0;  // particles filled
  bool fill_settled = true;
  long steps = 0;
  double wall_seconds = 0.0;
  std::string code_version;
  std::string finished_at;     // UTC, ISO 8601
  int escaped = 0;             // particles that left other than through the orifice
  bool stopped_early = false;  // its total discharge was ruled out (dem/early_stop.hpp)
  // Its vibration (dem::vibration_measures; 0 unvibrated): Gamma, the peak surface speed (m/s)
  // and the cycles run from t_vib to its stop.
  double gamma = 0.0, peak_speed = 0.0, cycles = 0.0;
  std::optional<double> ended;  // s: when it ended (t_end, a stop), its curve's last point
  // The part of wall_seconds spent in the fill it shared with the other frequencies of its
  // replicate (0: none shared; unknown for runs of schema 7 or older), and whether this run made
  // that fill (the one that pays for it in the batch's cost).
  std::optional<double> fill_seconds;
  bool fill_made = false;
};

// The wall time a set of runs cost: each run's own time, and each shared fill once. Runs of
// schema 7 or older, whose fill time was not recorded, count whole (their fill with every run).
double batch_seconds(const std::vector<StoredRun>& runs);

// A run's discharge curve: simulation time (s) and the fraction discharged by then.
struct CurvePoint {
  double t = 0.0, fraction = 0.0;
};

// What a cell holds, as the table and the report show it. The database's cells.kind stores the
// settled kinds as text (docs/database.md): to_string and cell_kind_from at that edge only.
enum class CellKind {
  none,          // no cell here (or a settled cell of a file without kinds)
  pending,       // not settled yet
  zero,          // flows unvibrated (bisection and statistical)
  bracket,       // bisection: f_crit between two probes
  estimate,      // statistical: f_crit with an interval
  infinite,      // no total discharge up to f_max
  no_data,       // statistical: every run unstable
  undetermined,  // statistical: no class of f_crit has the confidence asked
  grid,          // grid mode; probability mode is stored so too
  probability,   // probability mode, in a table: P(total) of the runs
};
const char* to_string(CellKind kind);  // none: ""
// The kind stored as `text` ("" is none); throws InputError for any other text.
CellKind cell_kind_from(const std::string& text);
inline std::ostream& operator<<(std::ostream& o, CellKind k) {
  return o << to_string(k);
}

// The json member's default constructor is noexcept (so is this struct's) but delegates to
// basic_json(value_t), whose JSON_THROW for an impossible case bugprone-exception-escape follows:
// a false positive, which nlohmann marks on its own constructor the same way.
// NOLINTNEXTLINE(bugprone-exception-escape): nlohmann::json's default constructor, see above
struct StoredCell {
  int cell = 0;
  nlohmann::json params;
  bool done = false;
  std::string f_crit;  // paper notation; empty until done
  // bisection: zero | bracket | infinite; statistical: zero | estimate | infinite | undetermined |
  // no_data; grid
  CellKind kind = CellKind::none;
  std::optional<double> lo, hi, slow_f;  // bisection bracket, Hz
  bool non_monotonic = false;
  std::string method;  // bisection | statistical | grid
  // statistical: f_crit's median and interval within [0, f_max] (Hz); runs that count, unstable
  // runs left out, the monotonicity test's p-value. Databases of search version 1 hold P(total)
  // at 0 or f_max (p_edge) and the design effect; version 2 the onset model's quantities below.
  std::optional<double> estimate, ci_lo, ci_hi, p_edge, p_edge_lo, p_edge_hi;
  int runs = 0, unstable = 0;
  std::optional<double> monotonic_p, design_effect;
  std::optional<Estimate> p0, p_max, f_on;
  std::optional<double> p_zero, p_infinite, p_effect, rho, fit_p;
  std::optional<std::pair<double, double>> onset_gap;  // Hz
  std::string decide;
  std::string onset;  // StatisticalResult::onset_text; empty before search version 2
};

struct FitPoint {
  double f = 0.0;  // Hz
  double p = 0.0, lo = 0.0, hi = 0.0;
};

// How a writable database journals its transactions. WAL lets readers (status, table) work
// while a sweep writes, but needs shared memory between processes on one host: on a network
// filesystem (NFS, Lustre) use the rollback journal.
enum class Journal { wal, rollback };

// The layout version of the database file (PRAGMA user_version). Files of an older schema (1: no
// user_version, before seeds were recorded; 2: before escaped particles were counted; 3: before
// runs could stop early; 4: before runs stored their Gamma, peak speed and cycles; 5: before the
// onset model's quantities, whose upgrade fits them to every statistical cell's stored runs; 6:
// before P0's Jeffreys interval, whose upgrade fits the cells again; 7: before runs stored
// their fill's time apart) are upgraded in place by any
// command that writes, and refused by read-only ones with the command to run.
inline constexpr int kSchemaVersion = 8;

// The lock file a running `hopperflow sweep` holds (flock, exclusive) beside its database: one
// sweep per file, and how `report` tells that a sweep is writing it.
inline std::string sweep_lock_path(const std::string& db) {
  return db + ".lock";
}

// The sweep hash recorded in a file of any schema, without changing it; "" when the file cannot
// be read or holds no sweep.
std::string stored_sweep_hash(const std::string& path);

class Store {
 public:
  // Opens (creating if needed) the database. Throws InputError if it cannot be opened or written.
  explicit Store(const std::string& path, bool read_only = false, Journal journal = Journal::wal);
  ~Store();
  Store(const Store&) = delete;
  Store& operator=(const Store&) = delete;

  // First use: records the definition, its hash, the cells (those of the shard) and the shard.
  // Later uses: refuses a database made by another definition (InputError naming both hashes)
  // or holding another shard.
  void attach(const SweepSpec& spec, const std::vector<Cell>& cells,
              const std::string& code_version, const Shard& shard = {});

  // The stored definition (for table/status), or null if the database holds no sweep.
  nlohmann::json definition() const;
  std::string hash() const;
  std::string code_version() const;  // of the invocation that created the database
  Shard shard() const;               // the part of the sweep this database holds (whole: 0/1)
  std::vector<Shard> merged_shards() const;  // shards merged into this database
  bool has_table(const std::string& name) const;
  bool has_column(const std::string& table, const std::string& column) const;

  std::vector<StoredCell> cells() const;
  std::vector<StoredRun> runs() const;
  std::optional<StoredRun> find_run(int cell, double f, std::uint64_t seed) const;
  std::vector<FitPoint> fit_curve(int cell) const;  // statistical cells: P(total | f) and band
  // Every run's discharge curve by run_id, thinned to at most `max_points` points a run (the
  // first and the last kept, the rest evenly spaced in the stored rows).
  std::map<long, std::vector<CurvePoint>> curves(std::size_t max_points) const;
  std::vector<CurvePoint> curve(long run_id) const;  // one run's, every stored point
  std::string created_at() const;                    // UTC, ISO 8601, when the database was made

  // Commits one finished run with its curve (one transaction; a run already stored is kept).
  void add_run(int cell, double f, std::uint64_t seed, const nlohmann::json& params,
               const dem::RunResult& r, FlowClass flow, const std::string& code_version);
  // Marks a cell settled with its f_crit (fcrit mode) or done (grid mode).
  void finish_cell(int cell, const FcritResult* fcrit, double f_max);
  // Marks a cell settled with its statistical f_crit and fitted curve (one transaction).
  void finish_statistical(int cell, const StatisticalResult& r, double f_max);
  int schema_version() const;
  // The schema the file had when this Store upgraded it on opening; 0 if it needed no upgrade.
  int upgraded_from() const { return upgraded_from_; }

  sqlite3* handle() const { return db_; }

 private:
  void exec(const std::string& sql) const;
  void upgrade(int from);  // schema `from` -> kSchemaVersion, in one transaction
  void upgrade_to_2();
  void fill_vibration_measures();
  void refit_statistical_cells();  // 5 -> 6
  void write_statistical(int cell, const StatisticalResult& r, double f_max);
  sqlite3* db_ = nullptr;
  std::string path_;
  int upgraded_from_ = 0;
};

}  // namespace hopperflow::sweeps
