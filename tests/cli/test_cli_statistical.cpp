// The statistical method end to end on the DEM (tests/data/sweeps/tiny-stat.json: 6 cells, 3
// seeds per probed frequency): table with intervals, resume after kill -9, shards merged = whole,
// 1 thread = 2 threads, bad settings refused before anything is written, and databases of the
// previous schema upgraded or refused.
#include <sqlite3.h>

#include <algorithm>
#include <catch2/catch.hpp>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <vector>

#include "background.hpp"
#include "db_query.hpp"
#include "run_command.hpp"
#include "sweeps/store.hpp"

namespace fs = std::filesystem;

namespace {
const std::string sweeps_dir = HOPPERFLOW_TEST_DATA "/sweeps/";
const std::string tiny = sweeps_dir + "tiny-stat.json";

std::string fresh(const std::string& name) {
  return fresh_temp_db("stat_" + name);
}

// Every run's result and every fitted curve, keyed so that the order of commits does not matter.
std::string results(const std::string& db) {
  return db_scalar(db,
                   "SELECT group_concat(x, '|') FROM (SELECT cell_id || ',' || f || ',' || seed || "
                   "',' || "
                   "discharged_fraction || ',' || IFNULL(t90, '') || ',' || stopped_early AS x "
                   "FROM runs ORDER BY cell_id, f, seed)") +
         "#" +
         db_scalar(db,
                   "SELECT group_concat(y, '|') FROM (SELECT cell_id || ',' || f || ',' || p || "
                   "',' || p_lo || "
                   "',' || p_hi AS y FROM fit_curves ORDER BY cell_id, f)");
}

std::string csv(const std::string& db) {
  return run_hopperflow("table --db " + db + " --format csv").out;
}

std::size_t runs_so_far(const std::string& db) {
  try {
    return fs::exists(db) ? hopperflow::sweeps::Store(db, true).runs().size() : 0;
  } catch (const std::exception&) {
    return 0;
  }
}
}  // namespace

TEST_CASE(
    "a statistical sweep ends with estimates, intervals and curves, and resumes without rerunning",
    "[cli][statistical]") {
  const std::string db = fresh("run");
  const CommandResult first = run_hopperflow("sweep " + tiny + " --db " + db + " --quiet");
  REQUIRE(first.status == 0);
  const std::size_t runs = runs_so_far(db);
  CHECK(runs >= std::size_t{6} * 6);  // every cell: 3 seeds at f = 0 and f_max at least
  CHECK(db_scalar(db, "PRAGMA user_version") == std::to_string(hopperflow::sweeps::kSchemaVersion));
  // Every frequency probed holds whole blocks of replicates: seeds 1-3, then 4-6 if probed again.
  CHECK(
      db_scalar(
          db,
          "SELECT COUNT(*) FROM (SELECT MIN(seed) AS lo, MAX(seed) AS hi, COUNT(*) AS n FROM runs "
          "GROUP BY cell_id, f) WHERE lo != 1 OR hi != n OR n % 3 != 0") == "0");
  CHECK(db_scalar(db,
                  "SELECT COUNT(*) FROM cells WHERE method = 'statistical' AND status = 'done'") ==
        "6");
  CHECK(db_scalar(db, "SELECT COUNT(DISTINCT cell_id) FROM fit_curves") == "6");
  // Each replicate's fill is shared by its frequencies: one run made it, every run of it holds
  // its time, part of the run's own wall time; the batch's cost counts it once.
  CHECK(db_scalar(db,
                  "SELECT COUNT(*) FROM runs WHERE fill_seconds IS NULL OR fill_seconds <= 0 "
                  "OR fill_seconds > wall_seconds") == "0");
  CHECK(db_scalar(db,
                  "SELECT COUNT(*) FROM (SELECT SUM(fill_made) AS made, MIN(fill_seconds) AS "
                  "lo, MAX(fill_seconds) AS hi FROM runs GROUP BY cell_id, seed) WHERE made "
                  "!= 1 OR lo != hi") == "0");
  {
    const auto stored = hopperflow::sweeps::Store(db, true).runs();
    double whole = 0.0, fills = 0.0, shared = 0.0;
    for (const auto& r : stored) {
      whole += r.wall_seconds;
      if (!r.fill_made) shared += *r.fill_seconds;
      fills += r.fill_made ? 1 : 0;
    }
    CHECK(fills < static_cast<double>(stored.size()));  // some fill served several frequencies
    CHECK(hopperflow::sweeps::batch_seconds(stored) == Approx(whole - shared).epsilon(1e-12));
  }
  // Every cell's stored run count is what its runs table holds.
  CHECK(db_scalar(db,
                  "SELECT COUNT(*) FROM cells c WHERE n_runs + n_unstable != "
                  "(SELECT COUNT(*) FROM runs r WHERE r.cell_id = c.cell_id)") == "0");
  const CommandResult again = run_hopperflow("sweep " + tiny + " --db " + db + " --quiet");
  CHECK(again.status == 0);
  CHECK_THAT(again.err, Catch::Contains("0 runs simulated"));
  CHECK(runs_so_far(db) == runs);
  const CommandResult md = run_hopperflow("table --db " + db);
  REQUIRE(md.status == 0);
  CHECK_THAT(md.out, Catch::Contains("where P(total | f) reaches 0.5 [90 % interval]") &&
                         Catch::Contains("P0 = P(total | 0), onset f_on") &&
                         Catch::Contains("3 seeds per probed frequency"));
  // Every settled cell's onset entry is the one stored.
  CHECK(db_scalar(db, "SELECT COUNT(*) FROM cells WHERE onset NOT LIKE 'P0 %'") == "0");
  const std::string table = csv(db);
  CHECK_THAT(table, Catch::StartsWith("group,B,h,kind,f_crit,ci_lo,ci_hi,p_zero,p_infinite,p0,"
                                      "p0_lo,p0_hi,p_max,p_max_lo,p_max_hi,f_on,"));
  CHECK(std::count(table.begin(), table.end(), '\n') == 7);
  const std::string pictures = (scratch_dir() / "stat_curves").string();
  fs::remove_all(pictures);
  const CommandResult curves = run_hopperflow("table --db " + db + " --curves " + pictures +
                                              " --heatmap " + pictures + "/heat.png");
  CHECK(curves.status == 0);
  int png = 0;
  for (const auto& e : fs::directory_iterator(pictures))
    png += e.path().extension() == ".png" ? 1 : 0;
  CHECK(png == 2 * 6 + 1);  // P(total | f) and the first break of each cell, the heat map
  CHECK_THAT(run_hopperflow("status --db " + db).out,
             Catch::Contains("6/6 settled") && Catch::Contains("complete") &&
                 Catch::Contains("of run time (each shared fill once)"));
}

TEST_CASE("a statistical sweep gives identical results on one and on two threads",
          "[cli][statistical][determinism]") {
  const std::string a = fresh("t1"), b = fresh("t2");
  REQUIRE(run_hopperflow("sweep " + tiny + " --db " + a + " --threads 1 --quiet").status == 0);
  REQUIRE(run_hopperflow("sweep " + tiny + " --db " + b + " --threads 2 --quiet").status == 0);
  CHECK(results(a) == results(b));  // bitwise: the numbers print with 17 digits
  CHECK(csv(a) == csv(b));
  CHECK(run_hopperflow("table --db " + a).out == run_hopperflow("table --db " + b).out);
}

TEST_CASE("a statistical sweep killed with SIGKILL resumes to the same table",
          "[cli][statistical][resume]") {
  const std::string reference = fresh("reference"), killed = fresh("killed");
  REQUIRE(run_hopperflow("sweep " + tiny + " --db " + reference + " --quiet").status == 0);
  Background sweep({"sweep", tiny, "--db", killed, "--quiet", "--threads", "2"});
  REQUIRE(sweep.started());
  Background::wait_for([&] { return runs_so_far(killed) >= 5; }, std::chrono::milliseconds(2));
  REQUIRE(sweep.kill_now());
  CHECK(runs_so_far(killed) < runs_so_far(reference));
  const CommandResult resumed = run_hopperflow("sweep " + tiny + " --db " + killed + " --quiet");
  REQUIRE(resumed.status == 0);
  CHECK_THAT(resumed.err, Catch::Contains("reused"));
  CHECK(results(killed) == results(reference));
  CHECK(csv(killed) == csv(reference));
  CHECK(db_scalar(killed, "PRAGMA integrity_check") == "ok");
  CHECK(
      db_scalar(killed,
                "SELECT COUNT(*) - COUNT(DISTINCT cell_id || ':' || f || ':' || seed) FROM runs") ==
      "0");
}

namespace {
// Field k (0-based) of the first table row of `bench early-stop` (the line after the dashes).
std::string replay_field(const std::string& out, int k) {
  const std::size_t dashes = out.find("|---");
  REQUIRE(dashes != std::string::npos);
  std::size_t at = out.find('\n', dashes) + 1;
  for (int i = 0; i <= k; ++i) at = out.find('|', at) + 1;
  const std::size_t end = out.find('|', at);
  return out.substr(at + 1, end - at - 2);
}
// The CSV without its first_break column: a run stopped early is censored at its stop, so its
// cell's first-break curves are read from fewer runs near t_end than without the stop.
std::string without_first_break(const std::string& csv) {
  std::vector<std::vector<std::string>> rows(1, std::vector<std::string>(1));
  bool quoted = false;
  for (const char ch : csv) {
    if (ch == '"') quoted = !quoted;
    if (!quoted && ch == ',')
      rows.back().emplace_back();
    else if (!quoted && ch == '\n')
      rows.emplace_back(1);
    else
      rows.back().back() += ch;
  }
  const auto drop = std::find(rows[0].begin(), rows[0].end(), "first_break") - rows[0].begin();
  REQUIRE(drop < static_cast<long>(rows[0].size()));
  std::string out;
  for (std::vector<std::string>& row : rows) {
    if (static_cast<long>(row.size()) > drop) row.erase(row.begin() + drop);
    for (std::size_t i = 0; i < row.size(); ++i) out += (i > 0 ? "," : "") + row[i];
    out += '\n';
  }
  return out;
}
}  // namespace

TEST_CASE("runs whose total is ruled out stop early, flagged, and change no class",
          "[cli][statistical][early_stop]") {
  const std::string on = fresh("early_on"), off = fresh("early_off");
  REQUIRE(run_hopperflow("sweep " + tiny + " --db " + on + " --quiet").status == 0);
  REQUIRE(run_hopperflow("sweep " + tiny + " --db " + off + " --quiet --early-stop 0").status == 0);
  const std::string stopped = db_scalar(on, "SELECT SUM(stopped_early) FROM runs");
  CHECK(std::stoi(stopped) > 0);
  CHECK(db_scalar(off, "SELECT SUM(stopped_early) FROM runs") == "0");
  CHECK(db_scalar(on, "SELECT COUNT(*) FROM runs WHERE stopped_early AND flow = 'total'") == "0");
  // The same runs with the same classes, the same table; fewer steps.
  const std::string classes =
      "SELECT group_concat(x, '|') FROM (SELECT cell_id || ',' || f || ',' || seed || ',' || "
      "(flow = 'total') AS x FROM runs ORDER BY cell_id, f, seed)";
  CHECK(db_scalar(on, classes) == db_scalar(off, classes));
  CHECK(without_first_break(csv(on)) == without_first_break(csv(off)));
  CHECK(std::stol(db_scalar(on, "SELECT SUM(steps) FROM runs")) <
        std::stol(db_scalar(off, "SELECT SUM(steps) FROM runs")));
  // The replay on the sweep that ran every run to its end finds the same stops, and no class
  // they would change.
  const CommandResult replay = run_hopperflow("bench early-stop --margins 2 -- " + off);
  INFO(replay.all());
  REQUIRE(replay.status == 0);
  CHECK(replay_field(replay.out, 5) == stopped);
  CHECK(replay_field(replay.out, 7) == "0");
  // The stored stops rerun in full: none becomes total, each follows its stored curve.
  const CommandResult rerun = run_hopperflow("bench early-stop --margins 2 --rerun 4 -- " + on);
  INFO(rerun.all());
  REQUIRE(rerun.status == 0);
  CHECK_THAT(rerun.out, Catch::Contains("| " + fs::path(on).filename().string() + " | " + stopped +
                                        " | 4 | 0 | 0 |"));
  // A margin below 1 would let a run stop while a total discharge was still possible.
  const std::string bad = fresh("early_bad");
  const CommandResult r = run_hopperflow("sweep " + tiny + " --db " + bad + " --early-stop 0.5");
  CHECK(r.status == 2);
  CHECK_THAT(r.err, Catch::Contains("--early-stop") && Catch::Contains(">= 1"));
  CHECK_FALSE(fs::exists(bad));
}

TEST_CASE("statistical shards merged give the whole sweep", "[cli][statistical][shard]") {
  const std::string whole = fresh("whole"), all = fresh("merged");
  REQUIRE(run_hopperflow("sweep " + tiny + " --db " + whole + " --quiet").status == 0);
  std::string parts;
  for (int i = 0; i < 3; ++i) {
    const std::string part = fresh("part" + std::to_string(i));
    REQUIRE(run_hopperflow("sweep " + tiny + " --quiet --shard " + std::to_string(i) + "/3 --db " +
                           part)
                .status == 0);
    parts += " " + part;
  }
  REQUIRE(run_hopperflow("merge --into " + all + parts).status == 0);
  CHECK(results(all) == results(whole));
  CHECK(csv(all) == csv(whole));
  const CommandResult twice = run_hopperflow("merge --into " + all + parts);
  CHECK(twice.status == 0);
  CHECK_THAT(twice.err, Catch::Contains("0 runs added"));
  CHECK(results(all) == results(whole));
}

TEST_CASE("bad statistical settings exit 2 naming the field, and write nothing",
          "[cli][statistical][errors]") {
  struct Case {
    std::string file, expect;
  };
  const std::vector<Case> cases{
      {"bad-replicates.json", "/fcrit/replicates"}, {"bad-level.json", "/fcrit/level"},
      {"bad-confidence.json", "/fcrit/confidence"}, {"bad-ci-width.json", "/fcrit/ci_width"},
      {"bad-max-runs.json", "/fcrit/max_runs"},     {"bad-check-above.json", "/fcrit/check_above"},
  };
  for (const Case& c : cases) {
    const std::string db = fresh("bad");
    const CommandResult r =
        run_hopperflow("sweep " + sweeps_dir + c.file + " --db " + db + " --quiet");
    INFO(c.file << "\n" << r.all());
    CHECK(r.status == 2);
    CHECK_THAT(r.err, Catch::Contains(c.expect));
    CHECK_FALSE(fs::exists(db));
  }
  const CommandResult budget = run_hopperflow("sweep " + sweeps_dir + "bad-max-runs.json --plan");
  CHECK(budget.status == 2);
  CHECK_THAT(budget.err, Catch::Contains("at least 2 x replicates (16)"));
}

TEST_CASE(
    "a database of the previous schema is refused by readers with the command that upgrades it",
    "[cli][statistical][schema]") {
  const std::string db = fresh("schema1");
  fs::copy_file(sweeps_dir + "schema1.sqlite", db, fs::copy_options::overwrite_existing);
  auto bytes = [](const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  };
  const std::string original = bytes(db);
  // Its sweep resumed: refused as another sweep (the hash rule changed), the file untouched.
  const CommandResult resume = run_hopperflow("sweep " + std::string(HOPPERFLOW_SOURCE_DIR) +
                                              "/sweeps/amplitude-2d.json --db " + db + " --quiet");
  CHECK(resume.status == 2);
  CHECK_THAT(resume.err, Catch::Contains("another sweep"));
  CHECK(bytes(db) == original);
  // An SQLite file that holds no sweep is not upgraded into one.
  const std::string other = fresh("not_a_sweep");
  {
    sqlite3* raw = nullptr;
    REQUIRE(sqlite3_open(other.c_str(), &raw) == SQLITE_OK);
    REQUIRE(sqlite3_exec(raw, "CREATE TABLE t (x)", nullptr, nullptr, nullptr) == SQLITE_OK);
    sqlite3_close(raw);
  }
  const std::string other_bytes = bytes(other);
  const CommandResult up_other = run_hopperflow("upgrade --db " + other);
  CHECK(up_other.status == 2);
  CHECK_THAT(up_other.err, Catch::Contains("holds no hopperflow sweep"));
  CHECK(bytes(other) == other_bytes);
  for (const std::string& command : {"table --db " + db, "status --db " + db}) {
    const CommandResult r = run_hopperflow(command);
    INFO(command << "\n" << r.all());
    CHECK(r.status == 2);
    CHECK_THAT(r.err, Catch::Contains("database schema 1") &&
                          Catch::Contains("hopperflow upgrade --db " + db));
  }
  const CommandResult up = run_hopperflow("upgrade --db " + db);
  REQUIRE(up.status == 0);
  const std::string current = "schema " + std::to_string(hopperflow::sweeps::kSchemaVersion);
  CHECK_THAT(up.err, Catch::Contains("upgraded to " + current));
  CHECK(db_scalar(db, "SELECT COUNT(*) FROM runs WHERE escaped != 0") == "0");
  CHECK(db_scalar(db, "PRAGMA user_version") == std::to_string(hopperflow::sweeps::kSchemaVersion));
  CHECK(db_scalar(db, "PRAGMA integrity_check") == "ok");
  CHECK(db_scalar(db, "SELECT COUNT(*) FROM runs WHERE seed = 1") ==
        db_scalar(db, "SELECT COUNT(*) FROM runs"));
  CHECK(
      db_scalar(
          db,
          "SELECT COUNT(*) FROM curves c LEFT JOIN runs r USING (run_id) WHERE r.run_id IS NULL") ==
      "0");
  // The upgraded file reads as before, byte for byte.
  std::ifstream golden(sweeps_dir + "schema1.md");
  const std::string expected((std::istreambuf_iterator<char>(golden)),
                             std::istreambuf_iterator<char>());
  CHECK(run_hopperflow("table --db " + db).out == expected);
  CHECK_THAT(run_hopperflow("upgrade --db " + db).err, Catch::Contains("already has " + current));
  // A file from a newer hopperflow is never misread.
  {
    const hopperflow::sweeps::Store store(db);
    REQUIRE(sqlite3_exec(store.handle(), "PRAGMA user_version = 99", nullptr, nullptr, nullptr) ==
            SQLITE_OK);
  }
  const CommandResult newer = run_hopperflow("table --db " + db);
  CHECK(newer.status == 2);
  CHECK_THAT(newer.err, Catch::Contains("schema 99") && Catch::Contains("newer"));
}
