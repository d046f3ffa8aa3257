// hopperflow sweep | merge | table | status: batches of DEM runs into SQLite (whole or by shard),
// merging shard databases, and the tables from them.

#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <thread>

#include "command.hpp"
#include "common/input_error.hpp"
#include "dem/scene.hpp"
#include "sweep_lock.hpp"
#include "sweeps/merge.hpp"
#include "sweeps/scheduler.hpp"
#include "sweeps/shard.hpp"
#include "sweeps/store.hpp"
#include "sweeps/sweep_spec.hpp"
#include "sweeps/table.hpp"
#include "version.hpp"

namespace hopperflow::cli {
namespace {

std::atomic<int> g_stop{0};

extern "C" void on_interrupt(int) {
  if (g_stop.exchange(1) != 0) _exit(130);  // second Ctrl-C: at once; committed runs are safe
  const char msg[] = "\nsweep: stopping after the runs in flight (Ctrl-C again to stop at once)\n";
  const ssize_t ignored = write(2, msg, sizeof msg - 1);
  (void)ignored;
}

struct SweepOptions {
  std::string file, db, shard;
  int threads = 0;  // 0: not given, one per hardware thread
  bool threads_given = false;
  double early_stop = 2.0;  // margin; 0: off
  bool quiet = false;
  bool plan = false;
  Format plan_format = Format::md;  // of --plan: md (text lines) or json
  sweeps::Journal journal = sweeps::Journal::wal;
};

std::string duration(double s) {
  char buf[32];
  if (s < 120)
    std::snprintf(buf, sizeof buf, "%.0f s", s);
  else if (s < 7200)
    std::snprintf(buf, sizeof buf, "%.1f min", s / 60);
  else
    std::snprintf(buf, sizeof buf, "%.1f h", s / 3600);
  return buf;
}

// The folder a file is to be made in must exist (`field` names the option).
void require_folder_of(const std::string& file, const std::string& field) {
  const auto dir = std::filesystem::path(file).parent_path();
  if (!dir.empty() && !std::filesystem::is_directory(dir))
    throw InputError(field, "folder '" + dir.string() + "' does not exist");
}

// --plan: the sweep and the cells it would run (the shard's), as text lines or as JSON.
int print_plan(const sweeps::SweepSpec& spec, const sweeps::Shard& shard,
               const std::vector<sweeps::Cell>& all, const std::vector<sweeps::Cell>& cells,
               Format format) {
  if (format == Format::json) {
    nlohmann::json listed = nlohmann::json::array();
    for (const sweeps::Cell& c : cells)
      listed.push_back({{"index", c.index}, {"params", c.params}});
    std::cout << nlohmann::json{{"name", spec.name},
                                {"hash", spec.hash},
                                {"cells", all.size()},
                                {"shard", shard.whole() ? nlohmann::json(nullptr)
                                                        : nlohmann::json(shard.text())},
                                {"listed", std::move(listed)}}
                     .dump(2)
              << "\n";
    return 0;
  }
  std::cout << "sweep " << spec.name << " (hash " << spec.hash << "): " << all.size() << " cells";
  if (!shard.whole()) std::cout << "; shard " << shard.text() << ": " << cells.size();
  std::cout << "\n";
  for (const sweeps::Cell& c : cells)
    std::cout << "  cell " << c.index << " " << c.params.dump() << "\n";
  return 0;
}

// Another definition's file, or one an earlier engine made, is refused before it is opened for
// writing (which would upgrade an older file in place).
void refuse_another_sweep(const std::string& db, const sweeps::SweepSpec& spec) {
  if (!std::filesystem::exists(db)) return;
  const std::string held = sweeps::stored_sweep_hash(db);
  if (const std::string why = sweeps::hash_mismatch(spec, held); !held.empty() && !why.empty())
    throw InputError("--db", "'" + db + "' " + why + ": use a new database file");
}

// --plan --db: whether the database holds this sweep, and made by which physics version.
void print_database_match(const std::string& db, const sweeps::SweepSpec& spec) {
  if (!std::filesystem::exists(db)) throw InputError("--db", "'" + db + "' does not exist");
  const std::string held = sweeps::stored_sweep_hash(db), why = sweeps::hash_mismatch(spec, held);
  std::cout << "database " << db << ": "
            << (held.empty() ? "holds no sweep yet"
                : why.empty()
                    ? "holds this sweep, physics version " + std::to_string(dem::kPhysicsVersion)
                    : why)
            << "\n";
}

// The progress line on stderr: runs done, rate and ETA, cells settled; at most once a second
// (and at the end).
class ProgressLine {
 public:
  void operator()(int done, int estimated, int cells_done, int cells_total) {
    const double t =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    if (t - last_print_ < 1.0 && cells_done < cells_total) return;  // at most once a second
    last_print_ = t;
    const double rate = done / std::max(t, 1e-9) * 60.0;
    const double eta = done > 0 ? (estimated - done) * t / done : 0.0;
    std::fprintf(stderr, "\rsweep: runs %d/~%d, %.1f runs/min, ETA %s, cells settled %d/%d   ",
                 done, estimated, rate, duration(std::max(0.0, eta)).c_str(), cells_done,
                 cells_total);
  }

 private:
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  double last_print_ = -1.0;
};

// Ctrl-C (or SIGTERM) stops after the runs in flight, while this lives; the default handlers come
// back on every exit.
struct InterruptHandlers {
  InterruptHandlers() {
    std::signal(SIGINT, on_interrupt);
    std::signal(SIGTERM, on_interrupt);
  }
  ~InterruptHandlers() {
    std::signal(SIGINT, SIG_DFL);
    std::signal(SIGTERM, SIG_DFL);
  }
  InterruptHandlers(const InterruptHandlers&) = delete;
  InterruptHandlers& operator=(const InterruptHandlers&) = delete;
};

// The closing lines of a sweep on stderr; exit 130 if it was interrupted.
int report_sweep(const sweeps::SweepSummary& s, int threads, bool quiet) {
  if (!quiet) std::fprintf(stderr, "\n");
  std::fprintf(stderr,
               "sweep: %d/%d cells settled; %d runs simulated, %d reused from the database; %s on "
               "%d threads; shared settled states saved %s of simulation\n",
               s.cells_done, s.cells_total, s.runs_new, s.runs_reused, duration(s.seconds).c_str(),
               threads, duration(s.saved_seconds).c_str());
  if (s.runs_stopped_early > 0)
    std::fprintf(stderr,
                 "sweep: %d runs stopped early (total ruled out), %.3f s of simulated time not "
                 "simulated\n",
                 s.runs_stopped_early, s.early_stop_seconds);
  if (s.interrupted) {
    std::fprintf(stderr, "sweep: interrupted; run the same command again to finish\n");
    return 130;
  }
  return 0;
}

int sweep(const SweepOptions& o) {
  // Everything is validated before the database is touched: a bad sweep writes nothing.
  const sweeps::SweepSpec spec = sweeps::load_sweep(o.file);
  const sweeps::Shard shard = o.shard.empty() ? sweeps::Shard{} : sweeps::parse_shard(o.shard);
  const std::vector<sweeps::Cell> all = sweeps::expand(spec);
  const std::vector<sweeps::Cell> cells = sweeps::cells_of(all, shard, spec.hash);
  if (o.threads_given && o.threads < 1) throw InputError("--threads", "must be >= 1");
  if (!(o.early_stop == 0.0 || o.early_stop >= 1.0))
    throw InputError("--early-stop", "must be 0 (off) or a margin >= 1");
  if (o.plan) {
    const int status = print_plan(spec, shard, all, cells, o.plan_format);
    if (!o.db.empty() && o.plan_format == Format::md) print_database_match(o.db, spec);
    return status;
  }
  if (o.plan_format != Format::md) throw InputError("--format", "is for --plan");
  if (o.db.empty()) throw InputError("--db", "is required (unless --plan)");
  require_folder_of(o.db, "--db");
  const SweepLock lock(o.db);
  refuse_another_sweep(o.db, spec);
  sweeps::Store store(o.db, false, o.journal);
  const std::string version = kVersion;
  store.attach(spec, cells, version, shard);
  if (!shard.whole())
    std::fprintf(stderr, "sweep: shard %s: %zu of the sweep's %zu cells%s\n", shard.text().c_str(),
                 cells.size(), all.size(), cells.empty() ? " (nothing to do)" : "");
  if (const std::string made_by = store.code_version(); made_by != version)
    std::fprintf(stderr, "sweep: note: the database was started by %s; new runs come from %s\n",
                 made_by.c_str(), version.c_str());
  sweeps::SweepOptions options;
  options.threads = o.threads > 0
                        ? o.threads
                        : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  options.code_version = version;
  options.early_stop_margin = o.early_stop;
  ProgressLine progress;
  if (!o.quiet)
    options.on_progress = [&progress](int done, int estimated, int cells_done, int cells_total) {
      progress(done, estimated, cells_done, cells_total);
    };
  g_stop = 0;
  sweeps::SweepSummary s;
  {
    const InterruptHandlers handlers;
    s = sweeps::run_sweep(spec, cells, store, options, g_stop);
  }
  return report_sweep(s, options.threads, o.quiet);
}

int table(const std::string& db, sweeps::TableFormat format, const std::string& out,
          const std::string& heatmap, const std::string& curves) {
  if (!std::filesystem::exists(db)) throw InputError("--db", "no database '" + db + "'");
  const sweeps::Store store(db, true);
  const sweeps::Tables t = sweeps::build_tables(store);
  print_or_write(out, sweeps::render(t, format));
  if (!curves.empty()) {
    const int n = sweeps::write_curves(store, t, curves);
    std::fprintf(stderr, "table: %d %s picture%s in %s\n", n,
                 t.probability ? "P(total)" : "P(total | f)", n == 1 ? "" : "s", curves.c_str());
  }
  if (!heatmap.empty()) {
    try {
      sweeps::write_heatmaps(t, heatmap);
    } catch (const std::runtime_error& e) {
      throw InputError("--heatmap", e.what());
    }
  }
  return 0;
}

int upgrade(const std::string& db) {
  if (!std::filesystem::exists(db)) throw InputError("--db", "no database '" + db + "'");
  if (sweeps::stored_sweep_hash(db).empty())
    throw InputError(
        "--db", "'" + db + "' holds no hopperflow sweep (or cannot be read): nothing to upgrade");
  // The rollback journal: an upgraded file stays one file (as the committed results are).
  const sweeps::Store store(db, false, sweeps::Journal::rollback);
  if (store.upgraded_from() == 0)
    std::fprintf(stderr, "upgrade: '%s' already has schema %d\n", db.c_str(),
                 sweeps::kSchemaVersion);
  else
    std::fprintf(stderr, "upgrade: '%s' upgraded to schema %d\n", db.c_str(),
                 sweeps::kSchemaVersion);
  return 0;
}

// One database: its progress and what is left.
int status_one(const std::string& db) {
  if (!std::filesystem::exists(db)) throw InputError("--db", "no database '" + db + "'");
  const sweeps::Store store(db, true);
  const auto def = store.definition();
  if (def.is_null()) throw InputError("--db", "the database holds no sweep");
  const auto cells = store.cells();
  const auto runs = store.runs();
  int done = 0;
  std::map<std::string, int> flows;
  for (const auto& c : cells) done += c.done ? 1 : 0;
  for (const auto& r : runs) ++flows[sweeps::to_string(r.flow)];
  int unsplit = 0;  // runs of schema 7 or older: their fill's time not recorded apart
  for (const auto& r : runs) unsplit += r.fill_seconds ? 0 : 1;
  std::cout << "sweep " << def.value("name", std::string("?")) << " (hash " << store.hash()
            << ")\n";
  if (const sweeps::Shard sh = store.shard(); !sh.whole())
    std::cout << "shard " << sh.text() << "\n";
  if (const auto merged = store.merged_shards(); !merged.empty()) {
    std::cout << "merged from:";
    for (const auto& m : merged) std::cout << " " << (m.whole() ? std::string("whole") : m.text());
    std::cout << "\n";
  }
  std::cout << "cells: " << done << "/" << cells.size() << " settled\n"
            << "runs: " << runs.size() << " stored (" << flows["total"] << " total, "
            << flows["partial"] << " partial, " << flows["none"] << " none), "
            << duration(sweeps::batch_seconds(runs)) << " of run time (each shared fill once"
            << (unsplit > 0 ? "; " + std::to_string(unsplit) +
                                  " older runs with their fill, not recorded apart"
                            : std::string())
            << ")\n";
  int shown = 0;
  for (const auto& c : cells)
    if (!c.done && shown++ < 20)
      std::cout << "  pending: cell " << c.cell << " " << c.params.dump() << "\n";
  if (done == static_cast<int>(cells.size())) std::cout << "complete\n";
  return 0;
}

// A set of shard databases: which shards are there, finished or not, and which are missing.
int status_shards(const std::vector<std::string>& dbs) {
  std::string hash, first;
  int count = 0;
  std::map<int, std::string> present;  // shard index -> state
  bool all_complete = true;
  for (const std::string& db : dbs) {
    if (!std::filesystem::exists(db)) throw InputError("--db", "no database '" + db + "'");
    const sweeps::Store store(db, true);
    if (store.definition().is_null()) throw InputError("--db", "'" + db + "' holds no sweep");
    const sweeps::Shard sh = store.shard();
    if (hash.empty()) hash = store.hash(), first = db, count = sh.count;
    if (store.hash() != hash)
      throw InputError("--db", "'" + db + "' belongs to another sweep (hash " + store.hash() +
                                   "; '" + first + "' has " + hash + ")");
    if (sh.count != count)
      throw InputError("--db", "'" + db + "' is shard " + sh.text() + " but '" + first +
                                   "' is one of " + std::to_string(count));
    int done = 0;
    const auto cells = store.cells();
    for (const auto& c : cells) done += c.done ? 1 : 0;
    const bool complete = done == static_cast<int>(cells.size());
    all_complete = all_complete && complete;
    std::cout << "shard " << sh.text() << ": " << db << ": " << done << "/" << cells.size()
              << " cells settled, " << store.runs().size() << " runs, "
              << (complete ? "complete" : "unfinished") << "\n";
    present[sh.index] = complete ? "complete" : "unfinished";
  }
  std::vector<int> missing;
  for (int i = 0; i < count; ++i)
    if (!present.count(i)) missing.push_back(i);
  if (!missing.empty()) {
    std::cout << "missing shards:";
    for (int i : missing) std::cout << " " << i << "/" << count;
    std::cout << "\n";
  }
  std::cout << (missing.empty() && all_complete
                    ? "all " + std::to_string(count) + " shards complete\n"
                    : std::string("incomplete\n"));
  return 0;
}

int status(const std::vector<std::string>& dbs) {
  return dbs.size() == 1 ? status_one(dbs.front()) : status_shards(dbs);
}

int merge(const std::string& into, const std::vector<std::string>& shards) {
  require_folder_of(into, "--into");
  const sweeps::MergeSummary m = sweeps::merge_databases(into, shards);
  std::fprintf(stderr,
               "merge: %d database%s into %s%s: %d runs added, %d already there; %d cells newly "
               "settled; %d/%d cells settled\n",
               m.sources, m.sources == 1 ? "" : "s", into.c_str(), m.created ? " (new)" : "",
               m.runs_added, m.runs_present, m.cells_settled, m.cells_done, m.cells_total);
  return 0;
}

// `hopperflow sweep`: runs a sweep file into a database.
void add_sweep_command(CLI::App& app, Action& action) {
  static SweepOptions sweep_options;
  CLI::App* sw = app.add_subcommand(
      "sweep",
      "Run a JSON sweep (schemas/sweep.schema.json) into an SQLite database: independent DEM\n"
      "runs in parallel threads, bisection on f for f_crit, every run committed as it finishes.\n"
      "Run the same command again after an interruption to finish; a database made by another\n"
      "definition is refused. Exit 130 if interrupted (Ctrl-C or SIGTERM).");
  sw->add_option("SWEEP", sweep_options.file, "Sweep file, e.g. sweeps/table4-2d-quick.json")
      ->required();
  sw->add_option("--db", sweep_options.db,
                 "SQLite database to create or resume (required unless --plan)");
  sw->add_option("--threads", sweep_options.threads,
                 "Worker threads (default: one per hardware thread)")
      ->each([](const std::string&) { sweep_options.threads_given = true; });
  sw->add_option(
      "--shard", sweep_options.shard,
      "Run only shard I of N (I/N, 0 <= I < N): every N-th cell of a fixed shuffle of the\n"
      "cells (--plan lists them), each bisection whole; one database per shard, merged\n"
      "later with `hopperflow merge`");
  sw->add_option("--journal", sweep_options.journal,
                 "wal (default: status and table can read while the sweep writes) or rollback\n"
                 "(for a database on a network filesystem such as NFS or Lustre, where WAL's\n"
                 "shared memory does not work; tools/slurm/submit uses it)")
      ->transform(CLI::CheckedTransformer(std::map<std::string, sweeps::Journal>{
          {"wal", sweeps::Journal::wal}, {"rollback", sweeps::Journal::rollback}}))
      ->default_str("wal");
  sw->add_option("--early-stop", sweep_options.early_stop,
                 "f_crit sweeps: stop a run once its total discharge is ruled out, i.e. even this\n"
                 "many times the fastest discharge of the cell's earlier rounds could not make it\n"
                 "total by t_end (runs.stopped_early = 1; docs/statistics.md); 0: every run goes\n"
                 "on to t_end. Changes no run's class, only the fraction a stopped run records")
      ->default_str("2");
  sw->add_flag("--quiet", sweep_options.quiet, "No progress line");
  sw->add_flag("--plan", sweep_options.plan,
               "Validate the sweep and list its cells (with --shard, the shard's) without running\n"
               "anything or writing a database; with --db, also whether that database holds this\n"
               "sweep and which physics version of the engine made it");
  sw->add_option(
        "--format", sweep_options.plan_format,
        "With --plan: text (default: a line for the sweep, one per cell) or json (name,\n"
        "hash, cells, shard, and the cells listed, for scripts such as tools/slurm/submit)")
      ->transform(CLI::CheckedTransformer(
          std::map<std::string, Format>{{"text", Format::md}, {"json", Format::json}}))
      ->default_str("text");
  sw->callback([&action] { action = [] { return sweep(sweep_options); }; });
}

// `hopperflow table`: the matrices of a database as text, heat maps and curves.
void add_table_command(CLI::App& app, Action& action) {
  static std::string table_db, table_out, table_heatmap, table_curves;
  static sweeps::TableFormat table_format = sweeps::TableFormat::md;
  CLI::App* tb =
      app.add_subcommand("table",
                         "Rebuild the Table 4 matrix from a sweep database: the DEM's f_crit, the\n"
                         "stress-arc prediction and, for the paper presets, the paper's value");
  tb->add_option("--db", table_db, "Sweep database")->required();
  tb->add_option("--format", table_format, "md|csv|tex")
      ->transform(CLI::CheckedTransformer(
          std::map<std::string, sweeps::TableFormat>{{"md", sweeps::TableFormat::md},
                                                     {"csv", sweeps::TableFormat::csv},
                                                     {"tex", sweeps::TableFormat::tex}}))
      ->default_str("md");
  tb->add_option("--out", table_out, "Write the table to this file instead of stdout");
  tb->add_option(
      "--heatmap", table_heatmap,
      "Also draw the matrix as a PNG heat map (statistical sweeps: coloured by the plateau\n"
      "P_max; probability sweeps: by P(total))");
  tb->add_option(
      "--curves", table_curves,
      "Statistical sweeps: draw every settled cell's P(total | f) with its band and its runs\n"
      "as points, one PNG per cell, into this folder; probability sweeps: P(total) against\n"
      "the row axis, a line per column value with its interval (p_total.png)");
  tb->callback([&action] {
    action = [] { return table(table_db, table_format, table_out, table_heatmap, table_curves); };
  });
}

// `hopperflow upgrade`: a database of an older schema upgraded in place.
void add_upgrade_command(CLI::App& app, Action& action) {
  static std::string upgrade_db;
  CLI::App* up = app.add_subcommand(
      "upgrade",
      "Upgrade a sweep database written by an older hopperflow to this one's schema, in\n"
      "place and in one transaction, leaving it in rollback-journal mode (sweep does it by\n"
      "itself; table, status and merge refuse an old file and name this command)");
  up->add_option("--db", upgrade_db, "Sweep database")->required();
  up->callback([&action] { action = [] { return upgrade(upgrade_db); }; });
}

// `hopperflow status`: the progress of a database or of a set of shards.
void add_status_command(CLI::App& app, Action& action) {
  static std::vector<std::string> status_dbs;
  CLI::App* st = app.add_subcommand(
      "status",
      "Progress of a sweep database and what is left; given several shard databases,\n"
      "which shards are complete, unfinished or missing");
  st->add_option("--db", status_dbs, "Sweep database; repeat (or list several) for a set of shards")
      ->required()
      ->expected(1, -1);
  st->callback([&action] { action = [] { return status(status_dbs); }; });
}

// `hopperflow merge`: shard databases into one.
void add_merge_command(CLI::App& app, Action& action) {
  static std::string merge_into;
  static std::vector<std::string> merge_shards;
  CLI::App* mg = app.add_subcommand(
      "merge",
      "Merge shard databases of one sweep into one: checks they share the sweep's hash, copies\n"
      "their runs and settled cells in one transaction, refuses conflicting results (nothing is\n"
      "written then) and adds nothing when merged again. The target is created if missing.");
  mg->add_option("--into", merge_into, "Database to merge into (e.g. all.sqlite)")->required();
  mg->add_option("SHARD", merge_shards, "Shard databases (any databases of the same sweep)")
      ->required();
  mg->callback([&action] { action = [] { return merge(merge_into, merge_shards); }; });
}

}  // namespace

// In this order in the help: sweep, table, upgrade, status, merge.
void add_sweep_commands(CLI::App& app, Action& action) {
  add_sweep_command(app, action);
  add_table_command(app, action);
  add_upgrade_command(app, action);
  add_status_command(app, action);
  add_merge_command(app, action);
}

}  // namespace hopperflow::cli
