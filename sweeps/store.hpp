// The SQLite record of a sweep (docs/database.md): the definition and its hash, the cells, every
// run with its parameters and results, the discharge curves, and each cell's f_crit. WAL
// journal; every finished run is committed in its own transaction, so a killed batch loses only
// the runs in flight and a restart redoes only those.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "dem/hopper.hpp"
#include "sweeps/bisection.hpp"
#include "sweeps/shard.hpp"
#include "sweeps/sweep_spec.hpp"

struct sqlite3;

namespace hopperflow::sweeps {

struct StoredRun {
  int cell = 0;
  double f = 0.0;
  double fraction = 0.0;
  std::optional<double> t50, t90;
  std::string status;
  std::string flow;  // none | partial | total
  double max_overlap = 0.0;
  double wall_seconds = 0.0;
};

struct StoredCell {
  int cell = 0;
  nlohmann::json params;
  bool done = false;
  std::string f_crit;  // paper notation; empty until done
  std::string kind;    // zero | bracket | infinite
  std::optional<double> lo, hi, slow_f;
  bool non_monotonic = false;
};

// How a writable database journals its transactions. WAL lets readers (status, table) work
// while a sweep writes, but needs shared memory between processes on one host: on a network
// filesystem (NFS, Lustre) use the rollback journal.
enum class Journal { wal, rollback };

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
  void attach(const SweepSpec& spec, const std::vector<Cell>& cells, const std::string& code_version,
              const Shard& shard = {});

  // The stored definition (for table/status), or null if the database holds no sweep.
  nlohmann::json definition() const;
  std::string hash() const;
  std::string code_version() const;  // of the invocation that created the database
  Shard shard() const;               // the part of the sweep this database holds (whole: 0/1)
  std::vector<Shard> merged_shards() const;  // shards merged into this database
  bool has_table(const std::string& name) const;

  std::vector<StoredCell> cells() const;
  std::vector<StoredRun> runs() const;
  std::optional<StoredRun> find_run(int cell, double f) const;

  // Commits one finished run with its curve (one transaction; a run already stored is kept).
  void add_run(int cell, double f, const nlohmann::json& params, const dem::RunResult& r,
               FlowClass flow, const std::string& code_version);
  // Marks a cell settled with its f_crit (fcrit mode) or done (grid mode).
  void finish_cell(int cell, const FcritResult* fcrit, double f_max);

  sqlite3* handle() const { return db_; }

 private:
  void exec(const std::string& sql) const;
  sqlite3* db_ = nullptr;
  std::string path_;
};

}  // namespace hopperflow::sweeps
