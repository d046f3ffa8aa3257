// The runs table described once: each column's name, SQL type and StoredRun member, from which
// the table's CREATE, the upgrade of an older file (the columns it lacks, added), the INSERT
// and the SELECT are made. A new column is one line in run_columns() (run_record.cpp) and its
// member in StoredRun.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "sweeps/statement.hpp"
#include "sweeps/store.hpp"

namespace hopperflow::sweeps {

struct RunColumn {
  using Member =
      std::variant<long StoredRun::*, int StoredRun::*, std::uint64_t StoredRun::*,
                   double StoredRun::*, std::optional<double> StoredRun::*, bool StoredRun::*,
                   std::string StoredRun::*, dem::RunStatus StoredRun::*, FlowClass StoredRun::*>;
  const char* name;
  const char* sql;  // type and constraints, as CREATE TABLE and ALTER TABLE ADD COLUMN take them
  Member member;
  bool inserted = true;  // false: SQLite assigns it (run_id)
};

// In the table's order.
const std::vector<RunColumn>& run_columns();

// CREATE TABLE IF NOT EXISTS `name` with every column and the table's constraints.
std::string runs_table_sql(const std::string& name);
// INSERT OR IGNORE of one run (every column but run_id); bind_run fills its parameters.
std::string run_insert_sql();
void bind_run(Statement& st, const StoredRun& r);
// SELECT of every column, then when the run ended (its curve's last point), FROM runs: append
// WHERE or ORDER BY. read_run reads a row of it.
std::string run_select_sql();
StoredRun read_run(const Statement& st);

}  // namespace hopperflow::sweeps
