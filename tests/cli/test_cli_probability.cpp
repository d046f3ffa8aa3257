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
