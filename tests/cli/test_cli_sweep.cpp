// `hopperflow sweep`, `table` and `status` end to end on a tiny sweep: bad files, resume after
// kill -9, thread-count independence.

#include <catch2/catch.hpp>
#include <chrono>
#include <cmath>
#include <filesystem>

#include "background.hpp"
#include "db_query.hpp"
#include "run_command.hpp"
#include "sweeps/store.hpp"

namespace fs = std::filesystem;

namespace {
const std::string sweeps_dir = HOPPERFLOW_TEST_DATA "/sweeps/";

std::string fresh_db(const std::string& name) {
  return fresh_temp_db(name);
}

std::size_t run_count(const std::string& db) {
  return hopperflow::sweeps::Store(db, true).runs().size();
}

// The same while another process may still be creating the file: 0 until its tables exist.
std::size_t runs_so_far(const std::string& db) {
  try {
    return fs::exists(db) ? run_count(db) : 0;
  } catch (const std::exception&) {
    return 0;
  }
}
}  // namespace

TEST_CASE("sweep refuses bad sweep files with exit 2, a clear message and no database",
          "[cli][sweep][errors]") {
  struct Case {
    std::string file, expect;
  };
  const std::vector<Case> cases{
      {"bad-missing-axes.json", "Missing required property 'axes'"},
      {"bad-wrong-type.json", "/axes/B"},
      {"bad-negative-b.json", "B=-12"},
      {"bad-h-beyond-wall.json", "h:"},
      {"bad-unknown-parameter.json", "frequency"},
      {"bad-fmax.json", "/fcrit/f_max"},
      {"bad-thresholds.json", "/thresholds"},
      {"bad-f-axis-in-fcrit.json", "/axes/f"},
      {"bad-table-axis.json", "/table/columns"},
      {"bad-missing-scene.json", "cannot open"},
      {"bad-not-json.json", "not valid JSON"},
      {"bad-mode.json", "/mode"},
      {"bad-probability-fcrit.json", "/fcrit"},
      {"bad-paper-value.json", "/paper/9/1"},
      {"no-such-file.json", "cannot open"},
  };
  for (const Case& c : cases) {
    const std::string db = fresh_db("bad");
    const CommandResult r =
        run_hopperflow("sweep " + sweeps_dir + c.file + " --db " + db + " --quiet");
    INFO(c.file << "\n" << r.all());
    CHECK(r.status == 2);
    CHECK_THAT(r.err, Catch::Contains(c.expect));
    CHECK_FALSE(fs::exists(db));
  }
  const CommandResult ro =
      run_hopperflow("sweep " + sweeps_dir + "tiny.json --db /proc/hopperflow.sqlite --quiet");
  CHECK(ro.status == 2);
  CHECK_THAT(ro.err, Catch::Contains("--db"));
  for (const char* threads : {"0", "-3"}) {
    const std::string db = fresh_db("bad");
    const CommandResult t = run_hopperflow("sweep " + sweeps_dir + "tiny.json --db " + db +
                                           " --threads " + threads + " --quiet");
    INFO("--threads " << threads << "\n" << t.all());
    CHECK(t.status == 2);
    CHECK_THAT(t.err, Catch::Contains("--threads: must be >= 1"));
    CHECK_FALSE(fs::exists(db));
  }
}

TEST_CASE("sweep runs, resumes without rerunning, and refuses another sweep's database",
          "[cli][sweep]") {
  const std::string db = fresh_db("tiny");
  const CommandResult first =
      run_hopperflow("sweep " + sweeps_dir + "tiny.json --db " + db + " --quiet");
  REQUIRE(first.status == 0);
  const std::size_t runs = run_count(db);
  CHECK(runs >= 6);
  const CommandResult again =
      run_hopperflow("sweep " + sweeps_dir + "tiny.json --db " + db + " --quiet");
  CHECK(again.status == 0);
  CHECK_THAT(again.err, Catch::Contains("0 runs simulated"));
  CHECK(run_count(db) == runs);
  const CommandResult other =
      run_hopperflow("sweep " + sweeps_dir + "tiny-other.json --db " + db + " --quiet");
  CHECK(other.status == 2);
  CHECK_THAT(other.err, Catch::Contains("another sweep"));
  CHECK(run_count(db) == runs);
  const CommandResult table = run_hopperflow("table --db " + db);
  CHECK(table.status == 0);
  CHECK_THAT(table.out, Catch::Contains("| B \\ h (D) |") && Catch::Contains("Stress-arc"));
  CHECK(run_hopperflow("table --db " + db + " --format csv").status == 0);
  CHECK(run_hopperflow("table --db " + db + " --format tex").status == 0);
  const CommandResult status = run_hopperflow("status --db " + db);
  CHECK(status.status == 0);
  CHECK_THAT(status.out, Catch::Contains("6/6 settled") && Catch::Contains("complete"));
}

TEST_CASE("one thread and two threads give identical results", "[cli][sweep][determinism]") {
  const std::string db1 = fresh_db("threads1"), db2 = fresh_db("threads2");
  REQUIRE(run_hopperflow("sweep " + sweeps_dir + "tiny.json --db " + db1 + " --threads 1 --quiet")
              .status == 0);
  REQUIRE(run_hopperflow("sweep " + sweeps_dir + "tiny.json --db " + db2 + " --threads 2 --quiet")
              .status == 0);
  const auto a = hopperflow::sweeps::Store(db1, true).runs();
  const auto b = hopperflow::sweeps::Store(db2, true).runs();
  REQUIRE(a.size() == b.size());
  for (std::size_t k = 0; k < a.size(); ++k) {
    CHECK(a[k].cell == b[k].cell);
    CHECK(a[k].f == b[k].f);
    CHECK(a[k].fraction == b[k].fraction);  // bitwise
    CHECK(a[k].t90 == b[k].t90);
  }
  CHECK(run_hopperflow("table --db " + db1 + " --format csv").out ==
        run_hopperflow("table --db " + db2 + " --format csv").out);
}

TEST_CASE("a sweep killed with SIGKILL resumes to the same table, intact and without duplicates",
          "[cli][sweep][resume]") {
  const std::string reference = fresh_db("reference"), killed = fresh_db("killed");
  REQUIRE(
      run_hopperflow("sweep " + sweeps_dir + "tiny.json --db " + reference + " --quiet").status ==
      0);
  Background sweep(
      {"sweep", sweeps_dir + "tiny.json", "--db", killed, "--quiet", "--threads", "1"});
  REQUIRE(sweep.started());
  // Kill it as soon as a run is committed, well before it ends.
  Background::wait_for([&] { return runs_so_far(killed) >= 1; }, std::chrono::milliseconds(5));
  REQUIRE(sweep.kill_now());
  const std::size_t partial = run_count(killed);
  CHECK(partial >= 1);
  CHECK(partial < run_count(reference));  // it really was cut short
  const CommandResult resumed =
      run_hopperflow("sweep " + sweeps_dir + "tiny.json --db " + killed + " --quiet");
  REQUIRE(resumed.status == 0);
  CHECK_THAT(resumed.err, Catch::Contains("reused"));
  CHECK(run_count(killed) == run_count(reference));
  CHECK(run_hopperflow("table --db " + killed + " --format csv").out ==
        run_hopperflow("table --db " + reference + " --format csv").out);
  const CommandResult check = run_hopperflow("status --db " + killed);
  CHECK_THAT(check.out, Catch::Contains("complete"));
  // Integrity and uniqueness, straight from SQLite.
  CHECK(db_scalar(killed, "PRAGMA integrity_check") == "ok");
  CHECK(db_scalar(killed, "SELECT COUNT(*) - COUNT(DISTINCT cell_id || ':' || f) FROM runs") ==
        "0");
}

TEST_CASE(
    "a sweep of unstable runs stores them as unstable with finite numbers and says so in the table",
    "[cli][sweep][stress]") {
  const std::string db = fresh_db("unstable");
  const CommandResult r =
      run_hopperflow("sweep " + sweeps_dir + "unstable.json --db " + db + " --quiet");
  REQUIRE(r.status == 0);
  const hopperflow::sweeps::Store store(db, true);
  const auto runs = store.runs();
  REQUIRE_FALSE(runs.empty());
  for (const auto& run : runs) {
    CHECK(run.status == hopperflow::dem::RunStatus::unstable);
    CHECK_FALSE(run.diagnostic.empty());
    CHECK(std::isfinite(run.fraction));
    CHECK(std::isfinite(run.max_overlap));
  }
  CHECK_THAT(run_hopperflow("table --db " + db).out, Catch::Contains("unstable"));
}

TEST_CASE(
    "a second sweep on a database that a running sweep holds is refused, and runs once it is free",
    "[cli][sweep][lock]") {
  const std::string db = fresh_db("locked");
  Background first({"sweep", sweeps_dir + "tiny.json", "--db", db, "--quiet", "--threads", "1"});
  REQUIRE(first.started());
  Background::wait_for([&] { return runs_so_far(db) >= 1; }, std::chrono::milliseconds(5));
  const CommandResult second =
      run_hopperflow("sweep " + sweeps_dir + "tiny.json --db " + db + " --quiet");
  REQUIRE(first.kill_now());  // the first was still running when the second was refused
  CHECK(second.status == 2);
  CHECK_THAT(second.err, Catch::Contains("another `hopperflow sweep` is running"));
  // The lock went with the killed process: the same command now finishes the sweep.
  const CommandResult resumed =
      run_hopperflow("sweep " + sweeps_dir + "tiny.json --db " + db + " --quiet");
  CHECK(resumed.status == 0);
  CHECK_THAT(run_hopperflow("status --db " + db).out, Catch::Contains("complete"));
}
