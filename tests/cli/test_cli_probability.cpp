// Probability mode end to end on the DEM (tests/data/sweeps/tiny-prob.json: 4 cells, 4 seeds
// each at the cell's own frequency): every replicate stored with its own seed, the table's k/n
// equal to the stored runs, the interval and the plot, resume, and 1 thread = 2 threads.
#include <catch2/catch.hpp>
#include <filesystem>
#include <regex>

#include "db_query.hpp"
#include "run_command.hpp"

namespace fs = std::filesystem;

namespace {
const std::string tiny_prob = std::string(HOPPERFLOW_TEST_DATA) + "/sweeps/tiny-prob.json";

std::string runs_of(const std::string& db) {
  return db_scalar(
      db,
      "SELECT group_concat(x, '|') FROM (SELECT cell_id || ',' || f || ',' || seed || ',' || "
      "discharged_fraction || ',' || flow AS x FROM runs ORDER BY cell_id, seed)");
}
}  // namespace

TEST_CASE("a probability sweep runs every replicate of every cell and tables k/n with its interval",
          "[cli][probability]") {
  const std::string db = fresh_temp_db("prob_run");
  const CommandResult first = run_hopperflow("sweep " + tiny_prob + " --db " + db + " --quiet");
  REQUIRE(first.status == 0);
  CHECK(db_scalar(db, "SELECT COUNT(*) FROM runs") == "16");
  // Seeds 1-4 in every cell, all at the cell's own frequency (0 here).
  CHECK(
      db_scalar(
          db,
          "SELECT COUNT(*) FROM (SELECT MIN(seed) AS lo, MAX(seed) AS hi, COUNT(*) AS n, "
          "MAX(f) AS f FROM runs GROUP BY cell_id) WHERE lo != 1 OR hi != 4 OR n != 4 OR f != 0") ==
      "0");
  CHECK(db_scalar(db, "SELECT COUNT(*) FROM cells WHERE status = 'done'") == "4");
  const CommandResult again = run_hopperflow("sweep " + tiny_prob + " --db " + db + " --quiet");
  CHECK(again.status == 0);
  CHECK_THAT(again.err, Catch::Contains("0 runs simulated"));

  const CommandResult md = run_hopperflow("table --db " + db);
  REQUIRE(md.status == 0);
  CHECK_THAT(md.out, Catch::Contains("P(total) [90 % interval] k/n; mean discharged fraction") &&
                         Catch::Contains("Clopper"));
  // Each DEM cell is "p [lo-hi] k/4" with k the cell's total runs in the database.
  const CommandResult table = run_hopperflow("table --db " + db + " --format csv");
  REQUIRE(table.status == 0);
  const std::regex cell(R"(\n,(4|9),([0-9.]+),(\d\.\d\d) \[(\d\.\d\d))"
                        "\u2013"
                        R"((\d\.\d\d)\] (\d)/4; fraction (\d\.\d\d),)");
  int seen = 0;
  for (auto it = std::sregex_iterator(table.out.begin(), table.out.end(), cell);
       it != std::sregex_iterator(); ++it) {
    const std::smatch& m = *it;
    const std::string k =
        db_scalar(db,
                  "SELECT COUNT(*) FROM runs r JOIN cells c USING (cell_id) WHERE "
                  "json_extract(c.params, '$.B') = " +
                      m[1].str() + " AND json_extract(c.params, '$.k_na') = " + m[2].str() +
                      " AND r.flow = 'total'");
    INFO(m[0].str());
    CHECK(m[6].str() == k);
    CHECK(std::stod(m[3].str()) == Approx(std::stod(k) / 4.0).margin(0.005));
    CHECK(std::stod(m[4].str()) <= std::stod(m[3].str()));
    CHECK(std::stod(m[5].str()) >= std::stod(m[3].str()));
    const std::string mean =
        db_scalar(db,
                  "SELECT printf('%.2f', AVG(r.discharged_fraction)) FROM runs r JOIN cells c "
                  "USING (cell_id) WHERE json_extract(c.params, '$.B') = " +
                      m[1].str() + " AND json_extract(c.params, '$.k_na') = " + m[2].str());
    CHECK(m[7].str() == mean);
    ++seen;
  }
  CHECK(seen == 4);
  const std::string pictures = (scratch_dir() / "prob_curves").string();
  fs::remove_all(pictures);
  const CommandResult curves = run_hopperflow("table --db " + db + " --curves " + pictures);
  CHECK(curves.status == 0);
  CHECK(fs::file_size(fs::path(pictures) / "p_total.png") > 1000);
}

TEST_CASE("a probability sweep gives identical results on one and on two threads",
          "[cli][probability][determinism]") {
  const std::string a = fresh_temp_db("prob_t1"), b = fresh_temp_db("prob_t2");
  REQUIRE(run_hopperflow("sweep " + tiny_prob + " --db " + a + " --threads 1 --quiet").status == 0);
  REQUIRE(run_hopperflow("sweep " + tiny_prob + " --db " + b + " --threads 2 --quiet").status == 0);
  CHECK(runs_of(a) == runs_of(b));
  CHECK(run_hopperflow("table --db " + a).out == run_hopperflow("table --db " + b).out);
}

TEST_CASE("every run stores its Gamma, peak speed and cycles, and an upgrade derives them again",
          "[cli][probability][vibration]") {
  const std::string db = fresh_temp_db("prob_gamma");
  const std::string sweep = std::string(HOPPERFLOW_TEST_DATA) + "/sweeps/tiny-gamma.json";
  REQUIRE(run_hopperflow("sweep " + sweep + " --db " + db + " --quiet").status == 0);
  CHECK(db_scalar(db, "SELECT COUNT(*) FROM runs") == "12");
  // The axis's Gamma is the run's, at the f it set: f = sqrt(Gamma g / A) / (2 pi), A = 0.3 D.
  const std::string A = "(0.3 * 1e-4)", w = "(2 * 3.141592653589793 * r.f)";
  CHECK(db_scalar(db,
                  "SELECT COUNT(*) FROM runs r JOIN cells c USING (cell_id) WHERE abs(r.gamma - "
                  "json_extract(c.params, '$.Gamma')) > 1e-9 OR abs(r.gamma - " +
                      A + " * " + w + " * " + w + " / 9.81) > 1e-9 OR abs(r.peak_speed - " + A +
                      " * " + w + ") > 1e-12") == "0");
  // Cycles: f (t_stop - t_vib), t_stop the last point of the run's curve; 0 unvibrated.
  CHECK(db_scalar(db,
                  "SELECT COUNT(*) FROM runs r WHERE abs(r.cycles - r.f * ((SELECT MAX(t) FROM "
                  "curves c WHERE c.run_id = r.run_id) - 0.035)) > 1e-9") == "0");
  CHECK(db_scalar(db, "SELECT COUNT(*) FROM runs WHERE f > 0 AND cycles <= 0") == "0");
  CHECK(
      db_scalar(db, "SELECT COUNT(*) FROM runs WHERE f = 0 AND gamma + peak_speed + cycles != 0") ==
      "0");
  const std::string md = run_hopperflow("table --db " + db).out;
  CHECK_THAT(md, Catch::Contains("Vibration at the cell's f") &&
                     Catch::Contains("\u0393 0.5; v ") && Catch::Contains("| 2 |") &&
                     Catch::Contains("unvibrated"));

  // The same file at schema 4, without the columns: the upgrade derives every run's values again.
  const std::string stored = db_scalar(
      db,
      "SELECT group_concat(gamma || ',' || peak_speed || ',' || cycles, '|') FROM (SELECT * "
      "FROM runs ORDER BY run_id)");
  const std::string old = fresh_temp_db("prob_gamma_v4");
  fs::copy_file(db, old, fs::copy_options::overwrite_existing);
  {
    sqlite3* raw = nullptr;
    REQUIRE(sqlite3_open(old.c_str(), &raw) == SQLITE_OK);
    CHECK(sqlite3_exec(raw,
                       "ALTER TABLE runs DROP COLUMN gamma; ALTER TABLE runs DROP COLUMN "
                       "peak_speed; ALTER TABLE runs DROP COLUMN cycles; ALTER TABLE runs DROP "
                       "COLUMN fill_seconds; ALTER TABLE runs DROP COLUMN fill_made; PRAGMA "
                       "user_version = 4;",
                       nullptr, nullptr, nullptr) == SQLITE_OK);
    sqlite3_close(raw);
  }
  const CommandResult refused = run_hopperflow("table --db " + old);
  CHECK(refused.status == 2);
  CHECK_THAT(refused.err, Catch::Contains("hopperflow upgrade --db"));
  REQUIRE(run_hopperflow("upgrade --db " + old).status == 0);
  CHECK(db_scalar(old, "PRAGMA user_version") ==
        std::to_string(hopperflow::sweeps::kSchemaVersion));
  CHECK(db_scalar(old,
                  "SELECT group_concat(gamma || ',' || peak_speed || ',' || cycles, '|') FROM "
                  "(SELECT * FROM runs ORDER BY run_id)") == stored);
  // Their fills' time was not recorded apart: unknown, and no run marked as having made one.
  CHECK(db_scalar(old, "SELECT COUNT(*) FROM runs WHERE fill_seconds IS NOT NULL OR fill_made") ==
        "0");
  CHECK(run_hopperflow("table --db " + old).out == md);
}

TEST_CASE("study arch reads every replicate's bed, the same on one and on two threads",
          "[cli][probability][arch]") {
  const CommandResult one = run_hopperflow("study arch " + tiny_prob + " --threads 1 --f 40");
  REQUIRE(one.status == 0);
  const CommandResult two = run_hopperflow("study arch " + tiny_prob + " --threads 2 --f 40");
  REQUIRE(two.status == 0);
  CHECK(one.out == two.out);
  // Four cells (B x k_na), each a row before vibration and one after, with its replicates.
  for (const char* cell :
       {"| B=4 k_na=0 |", "| B=4 k_na=0.25 |", "| B=9 k_na=0 |", "| B=9 k_na=0.25 |"}) {
    INFO(cell << "\n" << one.out);
    const std::size_t first = one.out.find(cell);
    REQUIRE(first != std::string::npos);
    CHECK(one.out.find(cell, first + 1) != std::string::npos);
  }
  CHECK_THAT(one.out, Catch::Contains("after vibration at 40 Hz"));
  // Not a probability sweep: refused, naming the file.
  const std::string fcrit = std::string(HOPPERFLOW_TEST_DATA) + "/sweeps/tiny-stat.json";
  const CommandResult bad = run_hopperflow("study arch " + fcrit);
  CHECK(bad.status == 2);
  CHECK_THAT(bad.err, Catch::Contains("tiny-stat.json") && Catch::Contains("probability"));
}

TEST_CASE("a probability table gives each cell's first break as a Kaplan-Meier median",
          "[cli][probability][survival]") {
  const std::string db = fresh_temp_db("prob_break");
  const std::string sweep = std::string(HOPPERFLOW_TEST_DATA) + "/sweeps/tiny-gamma.json";
  REQUIRE(run_hopperflow("sweep " + sweep + " --db " + db + " --quiet").status == 0);
  const std::string md = run_hopperflow("table --db " + db).out;
  const std::size_t title = md.find("Time from t_vib to the first break");
  REQUIRE(title != std::string::npos);
  // The row Gamma = 2: at each h the runs that broke, and with every run broken (no censoring)
  // the median is the ceil(n/2)-th smallest t10 - t_vib: with 2 runs, the smaller.
  const std::size_t row = md.find("\n| 2 |", title);
  REQUIRE(row != std::string::npos);
  const std::string line = md.substr(row + 1, md.find('\n', row + 1) - row - 1);
  INFO(line);
  for (const char* h : {"0", "3"}) {
    const std::string where =
        "FROM runs r JOIN cells c USING (cell_id) WHERE json_extract(c.params, '$.Gamma') = 2 AND "
        "json_extract(c.params, '$.h') = " +
        std::string(h);
    const std::string broke = db_scalar(db, "SELECT COUNT(t10) " + where);
    const std::string median = db_scalar(db, "SELECT printf('%.3f', MIN(t10) - 0.035) " + where);
    CHECK(broke == "2");
    CHECK_THAT(line, Catch::Contains("| " + median + " [") && Catch::Contains("s; 2/2 broke"));
  }
}
