#include "sweeps/run_record.hpp"

#include <type_traits>

namespace hopperflow::sweeps {

const std::vector<RunColumn>& run_columns() {
  using R = StoredRun;
  static const std::vector<RunColumn> columns{
      {"run_id", "INTEGER PRIMARY KEY", &R::run_id, false},
      {"cell_id", "INTEGER NOT NULL REFERENCES cells (cell_id)", &R::cell},
      {"f", "REAL NOT NULL", &R::f},
      {"seed", "INTEGER NOT NULL", &R::seed},
      {"params", "TEXT NOT NULL", &R::params},
      {"status", "TEXT NOT NULL", &R::status},
      {"diagnostic", "TEXT", &R::diagnostic},
      {"flow", "TEXT NOT NULL", &R::flow},
      {"discharged_fraction", "REAL NOT NULL", &R::fraction},
      {"t10", "REAL", &R::t10},
      {"t50", "REAL", &R::t50},
      {"t90", "REAL", &R::t90},
      {"max_overlap", "REAL NOT NULL", &R::max_overlap},
      {"N", "INTEGER NOT NULL", &R::N},
      {"fill_settled", "INTEGER NOT NULL", &R::fill_settled},
      {"steps", "INTEGER NOT NULL", &R::steps},
      {"wall_seconds", "REAL NOT NULL", &R::wall_seconds},
      {"code_version", "TEXT NOT NULL", &R::code_version},
      {"finished_at", "TEXT NOT NULL", &R::finished_at},
      {"escaped", "INTEGER NOT NULL DEFAULT 0", &R::escaped},              // schema 3
      {"stopped_early", "INTEGER NOT NULL DEFAULT 0", &R::stopped_early},  // schema 4
      {"gamma", "REAL NOT NULL DEFAULT 0", &R::gamma},                     // schema 5
      {"peak_speed", "REAL NOT NULL DEFAULT 0", &R::peak_speed},
      {"cycles", "REAL NOT NULL DEFAULT 0", &R::cycles},
      {"fill_seconds", "REAL", &R::fill_seconds},  // schema 8
      {"fill_made", "INTEGER NOT NULL DEFAULT 0", &R::fill_made},
  };
  return columns;
}

std::string runs_table_sql(const std::string& name) {
  std::string sql = "CREATE TABLE IF NOT EXISTS " + name + " (\n";
  for (const RunColumn& c : run_columns()) sql += "  " + std::string(c.name) + " " + c.sql + ",\n";
  return sql + "  UNIQUE (cell_id, f, seed)\n);\n";
}

std::string run_insert_sql() {
  std::string names, marks;
  for (const RunColumn& c : run_columns()) {
    if (!c.inserted) continue;
    names += (names.empty() ? "" : ", ") + std::string(c.name);
    marks += marks.empty() ? "?" : ", ?";
  }
  return "INSERT OR IGNORE INTO runs (" + names + ") VALUES (" + marks + ")";
}

void bind_run(Statement& st, const StoredRun& r) {
  int i = 0;
  for (const RunColumn& c : run_columns()) {
    if (!c.inserted) continue;
    ++i;
    std::visit(
        [&](auto member) {
          using T = std::remove_cvref_t<decltype(r.*member)>;
          const T& v = r.*member;
          if constexpr (std::is_same_v<T, bool>)
            st.bind(i, v ? 1 : 0);
          else if constexpr (std::is_same_v<T, std::uint64_t>)
            st.bind(i, static_cast<long>(v));
          else if constexpr (std::is_same_v<T, dem::RunStatus> || std::is_same_v<T, FlowClass>)
            st.bind(i, std::string(to_string(v)));
          else
            st.bind(i, v);
        },
        c.member);
  }
}

std::string run_select_sql() {
  std::string sql = "SELECT ";
  for (const RunColumn& c : run_columns()) sql += std::string(c.name) + ", ";
  return sql + "(SELECT MAX(c.t) FROM curves c WHERE c.run_id = runs.run_id) FROM runs";
}

StoredRun read_run(const Statement& st) {
  StoredRun r;
  int i = 0;
  for (const RunColumn& c : run_columns()) {
    std::visit(
        [&](auto member) {
          using T = std::remove_cvref_t<decltype(r.*member)>;
          T& v = r.*member;
          if constexpr (std::is_same_v<T, bool>)
            v = st.integer(i) != 0;
          else if constexpr (std::is_same_v<T, long> || std::is_same_v<T, std::uint64_t>)
            v = static_cast<T>(sqlite3_column_int64(st.raw(), i));
          else if constexpr (std::is_same_v<T, int>)
            v = st.integer(i);
          else if constexpr (std::is_same_v<T, double>)
            v = st.real(i);
          else if constexpr (std::is_same_v<T, std::optional<double>>)
            v = st.opt(i);
          else if constexpr (std::is_same_v<T, dem::RunStatus>)
            v = dem::run_status_from(st.text(i));
          else if constexpr (std::is_same_v<T, FlowClass>)
            v = flow_class_from(st.text(i));
          else
            v = st.text(i);
        },
        c.member);
    ++i;
  }
  r.ended = st.opt(i);
  return r;
}

}  // namespace hopperflow::sweeps
