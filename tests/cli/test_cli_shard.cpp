// `hopperflow sweep --shard`, `merge` and `status` on shards, end to end on the tiny sweep.
#include <sqlite3.h>

#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <set>

#include "db_query.hpp"
#include "run_command.hpp"
#include "sweeps/store.hpp"

namespace fs = std::filesystem;

namespace {
const std::string sweeps_dir = HOPPERFLOW_TEST_DATA "/sweeps/";

std::string fresh(const std::string& name) {
  return fresh_temp_db("shard_" + name);
}

// Everything a merge writes, as one comparable text (run ids included).
std::string contents(const std::string& db) {
  return db_scalar(db,
                   "SELECT group_concat(x, '|') FROM (SELECT run_id || ',' || cell_id || ',' || f "
                   "|| ',' || "
                   "discharged_fraction || ',' || flow AS x FROM runs ORDER BY run_id)") +
         "#" + db_scalar(db, "SELECT COUNT(*) || ',' || SUM(fraction) FROM curves") + "#" +
         db_scalar(db,
                   "SELECT group_concat(cell_id || status || IFNULL(f_crit, ''), '|') FROM cells") +
         "#" +
         db_scalar(db, "SELECT group_concat(shard_index || '/' || shard_count) FROM merged_shards");
}

// The tiny sweep whole and as three shards; `tag` keeps the files of concurrent tests apart.
struct Shards {
  std::string tag;
  std::string whole = fresh(tag + "whole");
  std::vector<std::string> parts;
  explicit Shards(std::string t) : tag(std::move(t)) {
    REQUIRE(run_hopperflow("sweep " + sweeps_dir + "tiny.json --db " + whole + " --quiet").status ==
            0);
    for (int i = 0; i < 3; ++i) {
      parts.push_back(fresh(tag + "part" + std::to_string(i)));
      const CommandResult r = run_hopperflow("sweep " + sweeps_dir + "tiny.json --quiet --shard " +
                                             std::to_string(i) + "/3 --db " + parts.back());
      REQUIRE(r.status == 0);
      CHECK_THAT(r.err,
                 Catch::Contains("shard " + std::to_string(i) + "/3: 2 of the sweep's 6 cells"));
    }
  }
  std::string list(std::size_t n) const {
    std::string s;
    for (std::size_t k = 0; k < n; ++k) s += " " + parts[k];
    return s;
  }
};
}  // namespace

TEST_CASE("shards merged equal the whole sweep, and merging twice adds nothing",
          "[cli][shard][merge]") {
  const Shards sh("equal");
  for (std::size_t i = 0; i < 3; ++i) {
    CHECK(db_scalar(sh.parts[i], "SELECT shard_index || '/' || shard_count FROM shard") ==
          std::to_string(i) + "/3");
    CHECK(db_scalar(sh.parts[i], "SELECT hash FROM sweep") ==
          db_scalar(sh.whole, "SELECT hash FROM sweep"));
    CHECK(db_scalar(sh.parts[i], "SELECT COUNT(*) FROM cells") == "2");
  }
  // Together the shards hold every cell once.
  std::multiset<std::string> ids;
  for (const std::string& p : sh.parts)
    for (const std::string& id : {db_scalar(p, "SELECT MIN(cell_id) FROM cells"),
                                  db_scalar(p, "SELECT MAX(cell_id) FROM cells")})
      ids.insert(id);
  CHECK(std::set<std::string>(ids.begin(), ids.end()).size() == 6);
  const std::string all = fresh("all");
  const CommandResult once = run_hopperflow("merge --into " + all + sh.list(3));
  REQUIRE(once.status == 0);
  CHECK_THAT(once.err, Catch::Contains("(new)") && Catch::Contains("6/6 cells settled"));
  const std::string after_once = contents(all);
  const CommandResult twice = run_hopperflow("merge --into " + all + sh.list(3));
  REQUIRE(twice.status == 0);
  CHECK_THAT(twice.err, Catch::Contains("0 runs added"));
  CHECK(contents(all) == after_once);
  CHECK(db_scalar(all, "SELECT COUNT(*) FROM runs") ==
        db_scalar(sh.whole, "SELECT COUNT(*) FROM runs"));
  CHECK(db_scalar(all, "SELECT COUNT(*) FROM curves") ==
        db_scalar(sh.whole, "SELECT COUNT(*) FROM curves"));
  CHECK(run_hopperflow("table --db " + all + " --format csv").out ==
        run_hopperflow("table --db " + sh.whole + " --format csv").out);
  // The whole-sweep database holds the same physics: merging it too is not a conflict.
  const CommandResult same = run_hopperflow("merge --into " + all + " " + sh.whole);
  CHECK(same.status == 0);
  CHECK_THAT(same.err, Catch::Contains("0 runs added"));
  const CommandResult status = run_hopperflow("status --db " + all);
  CHECK_THAT(status.out,
             Catch::Contains("merged from: whole 0/3 1/3 2/3") && Catch::Contains("complete"));
}

TEST_CASE("a merge in steps: a partial merge leaves cells pending, the rest completes it",
          "[cli][shard][merge]") {
  const Shards sh("steps");
  const std::string all = fresh("steps");
  REQUIRE(run_hopperflow("merge --into " + all + " " + sh.parts[1]).status == 0);
  const CommandResult partial = run_hopperflow("status --db " + all);
  CHECK_THAT(partial.out, Catch::Contains("2/6 settled") && Catch::Contains("pending: cell"));
  REQUIRE(run_hopperflow("merge --into " + all + " " + sh.parts[0] + " " + sh.parts[2]).status ==
          0);
  CHECK(run_hopperflow("table --db " + all + " --format csv").out ==
        run_hopperflow("table --db " + sh.whole + " --format csv").out);
}

TEST_CASE("status on a set of shards names the missing and the unfinished",
          "[cli][shard][status]") {
  const Shards sh("status");
  const CommandResult two = run_hopperflow("status --db " + sh.list(2));
  REQUIRE(two.status == 0);
  CHECK_THAT(two.out, Catch::Contains("shard 0/3") && Catch::Contains("complete") &&
                          Catch::Contains("missing shards: 2/3") && Catch::Contains("incomplete"));
  CHECK_THAT(run_hopperflow("status --db " + sh.list(3)).out,
             Catch::Contains("all 3 shards complete"));
  // An unfinished shard: a cell put back to pending.
  {
    const hopperflow::sweeps::Store store(sh.parts[2]);
    REQUIRE(
        sqlite3_exec(
            store.handle(),
            "UPDATE cells SET status = 'pending' WHERE cell_id = (SELECT MIN(cell_id) FROM cells)",
            nullptr, nullptr, nullptr) == SQLITE_OK);
  }
  CHECK_THAT(run_hopperflow("status --db " + sh.list(3)).out, Catch::Contains("shard 2/3") &&
                                                                  Catch::Contains("unfinished") &&
                                                                  Catch::Contains("incomplete"));
  // Resuming the shard redoes only that cell's bisection, from its stored runs.
  const CommandResult resumed =
      run_hopperflow("sweep " + sweeps_dir + "tiny.json --quiet --shard 2/3 --db " + sh.parts[2]);
  CHECK(resumed.status == 0);
  CHECK_THAT(resumed.err, Catch::Contains("0 runs simulated"));
  CHECK_THAT(run_hopperflow("status --db " + sh.list(3)).out,
             Catch::Contains("all 3 shards complete"));
}

TEST_CASE("merge refuses conflicts, other sweeps and shards as targets, writing nothing",
          "[cli][shard][errors]") {
  const Shards sh("errors");
  const std::string all = fresh("conflict");
  REQUIRE(run_hopperflow("merge --into " + all + sh.list(3)).status == 0);
  const std::string before = contents(all);
  // A shard whose stored result for one (cell, f) differs.
  const std::string forged = fresh("forged");
  fs::copy_file(sh.parts[1], forged);
  {
    const hopperflow::sweeps::Store store(forged);
    REQUIRE(sqlite3_exec(store.handle(),
                         "UPDATE runs SET discharged_fraction = 0.5 WHERE run_id = 1", nullptr,
                         nullptr, nullptr) == SQLITE_OK);
  }
  const CommandResult conflict = run_hopperflow("merge --into " + all + " " + forged);
  CHECK(conflict.status == 2);
  CHECK_THAT(conflict.err, Catch::Contains("conflict in cell") &&
                               Catch::Contains("discharged_fraction") &&
                               Catch::Contains("nothing was merged"));
  CHECK(contents(all) == before);
  // Two sources that disagree, into a new file: the file is not created.
  const std::string fresh_target = fresh("never");
  const CommandResult pair =
      run_hopperflow("merge --into " + fresh_target + " " + sh.parts[1] + " " + forged);
  CHECK(pair.status == 2);
  CHECK_FALSE(fs::exists(fresh_target));
  // Another sweep's database.
  const std::string other = fresh("other");
  REQUIRE(
      run_hopperflow("sweep " + sweeps_dir + "tiny-other.json --db " + other + " --quiet").status ==
      0);
  const CommandResult mixed = run_hopperflow("merge --into " + all + " " + other);
  CHECK(mixed.status == 2);
  CHECK_THAT(mixed.err, Catch::Contains("another sweep"));
  CHECK(contents(all) == before);
  // A shard as the target, a missing source, a shard into itself, a shard mismatch on resume.
  CHECK_THAT(run_hopperflow("merge --into " + sh.parts[0] + " " + sh.parts[1]).err,
             Catch::Contains("is shard 0/3 itself"));
  CHECK_THAT(run_hopperflow("merge --into " + all + " /nonexistent.sqlite").err,
             Catch::Contains("no database"));
  CHECK_THAT(run_hopperflow("merge --into " + all + " " + all).err,
             Catch::Contains("target of the merge"));
  // An empty file as the target is taken as new; an empty file as a source is refused.
  const std::string empty = fresh("empty");
  { std::ofstream touch(empty); }
  CHECK(run_hopperflow("merge --into " + empty + " " + sh.parts[0]).status == 0);
  const std::string empty_source = fresh("empty_source");
  { std::ofstream touch(empty_source); }
  const CommandResult none = run_hopperflow("merge --into " + fresh("unused") + " " + empty_source);
  CHECK(none.status == 2);
  CHECK_THAT(none.err, Catch::Contains("holds no sweep"));
  const CommandResult wrong =
      run_hopperflow("sweep " + sweeps_dir + "tiny.json --quiet --shard 1/3 --db " + sh.parts[0]);
  CHECK(wrong.status == 2);
  CHECK_THAT(wrong.err, Catch::Contains("holds shard 0/3, not shard 1/3"));
  CHECK(run_hopperflow("sweep " + sweeps_dir + "tiny.json --quiet --shard 3/3 --db " + fresh("bad"))
            .status == 2);
  CHECK(contents(all) == before);
}

TEST_CASE("sweep --plan --format json gives the name, hash and cells that the text plan gives",
          "[cli][sweep][plan]") {
  const CommandResult text = run_hopperflow("sweep " + sweeps_dir + "tiny.json --plan --shard 1/3");
  const CommandResult js =
      run_hopperflow("sweep " + sweeps_dir + "tiny.json --plan --shard 1/3 --format json");
  INFO(text.all() << js.all());
  REQUIRE(text.status == 0);
  REQUIRE(js.status == 0);
  const nlohmann::json plan = nlohmann::json::parse(js.out);
  CHECK(plan["name"] == "tiny");
  CHECK(plan["cells"] == 6);
  CHECK(plan["shard"] == "1/3");
  const std::string first = text.out.substr(0, text.out.find('\n'));
  CHECK(first == "sweep tiny (hash " + plan["hash"].get<std::string>() +
                     "): 6 cells; shard 1/3: " + std::to_string(plan["listed"].size()));
  for (const nlohmann::json& c : plan["listed"])
    CHECK_THAT(text.out, Catch::Contains("  cell " + std::to_string(c["index"].get<int>()) + " " +
                                         c["params"].dump()));
  const CommandResult whole =
      run_hopperflow("sweep " + sweeps_dir + "tiny.json --plan --format json");
  CHECK(nlohmann::json::parse(whole.out)["shard"].is_null());
  CHECK(nlohmann::json::parse(whole.out)["listed"].size() == 6);
  // --format is for --plan only, and takes text or json.
  CHECK(run_hopperflow("sweep " + sweeps_dir + "tiny.json --db " + fresh_temp_db("plan_format") +
                       " --format json")
            .status == 2);
  CHECK(run_hopperflow("sweep " + sweeps_dir + "tiny.json --plan --format csv").status == 2);
}
