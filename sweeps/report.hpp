// The HTML report of sweep databases (docs/report.md): one self-contained page (data, styles,
// scripts and the chart library inlined; no request leaves the file) with each database's
// definition, progress, f_crit matrix beside the stress-arc prediction and the paper's value, and
// behind every cell its P(total | f), its runs and their discharge curves. Read-only: a database
// a sweep is writing gives a page of what is stored so far.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "sweeps/store.hpp"

namespace hopperflow::sweeps {

struct ReportOptions {
  std::vector<std::string> dbs;       // sweep databases, shown side by side in this order
  std::string out;                    // folder of index.html (created if missing)
  int refresh = 0;                    // s: the page reloads itself this often; 0 never
  std::vector<std::string> run_dirs;  // `run --out` folders (or folders of them) to link
};

// Points kept of each run's discharge curve on the page (the stored curve has one a millisecond).
inline constexpr std::size_t kReportCurvePoints = 120;

// What the page shows of one database, as the JSON its script reads. `path` is how the file is
// named on the page; `run_dirs` are matched to the database's runs by their scene (the cell's axis
// values, f and seed), their files linked relative to `out`.
nlohmann::json report_data(const Store& store, const std::string& path,
                           const std::vector<std::string>& run_dirs = {},
                           const std::string& out = ".");

// The whole page for the databases' data (report_data each).
std::string render_report(const std::vector<nlohmann::json>& databases, int refresh);

// Opens every database read-only and writes OUT/index.html through a temporary file renamed into
// place (replace_file), so a reader never sees half a page. Throws InputError naming --db (missing,
// not a database, not a sweep, unknown schema) or --out (cannot be written). Returns the page's
// path.
std::string write_report(const ReportOptions& options);

// Whether a `hopperflow sweep` holds the lock of database `path` now (it is being written).
bool sweep_running(const std::string& path);

}  // namespace hopperflow::sweeps
