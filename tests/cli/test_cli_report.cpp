// hopperflow report: what the page holds, the run folders it links, and its refusals. The page in a
// real browser is tests/report/browser_test.py.
#include <sqlite3.h>

#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "db_query.hpp"
#include "run_command.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

const std::string kResults = std::string(HOPPERFLOW_SOURCE_DIR) + "/results/";

// A fresh, empty folder in the scratch folder for one test.
std::string fresh_dir(const std::string& name) {
  const fs::path dir = scratch_dir() / ("report_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir.string();
}

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void exec_sql(const std::string& db, const std::string& sql) {
  sqlite3* h = nullptr;
  REQUIRE(sqlite3_open(db.c_str(), &h) == SQLITE_OK);
  char* error = nullptr;
  const int rc = sqlite3_exec(h, sql.c_str(), nullptr, nullptr, &error);
  INFO((error ? error : ""));
  sqlite3_free(error);
  sqlite3_close(h);
  REQUIRE(rc == SQLITE_OK);
}

// The data the page's script reads: the JSON inside <script id="report-data">.
json page_data(const std::string& page) {
  const std::string open = "<script type=\"application/json\" id=\"report-data\">";
  const std::size_t a = page.find(open);
  REQUIRE(a != std::string::npos);
  const std::size_t b = page.find("</script>", a);
  REQUIRE(b != std::string::npos);
  return json::parse(page.substr(a + open.size(), b - a - open.size()));
}

int count(const std::string& text, const std::string& what) {
  int n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

}  // namespace

TEST_CASE("report writes one self-contained page holding each database's cells, runs and curves",
          "[cli][report]") {
  const std::string db = kResults + "fig11-3d.sqlite";
  const std::string out = fresh_dir("data");
  const CommandResult r = run_hopperflow("report --db " + db + " --out " + out);
  INFO(r.all());
  REQUIRE(r.status == 0);
  REQUIRE(fs::directory_iterator(out)->path().filename() == "index.html");  // nothing else left
  const std::string page = read_file(out + "/index.html");
  // Self-contained: no element loads anything, the chart library is inside.
  CHECK(page.find("<script src") == std::string::npos);
  CHECK(page.find("<link") == std::string::npos);
  CHECK(page.find("Chart.js v") != std::string::npos);
  CHECK(count(page, "</script>") == 3);  // the data, the library, the page's script

  const json data = page_data(page);
  REQUIRE(data["databases"].size() == 1);
  const json& d = data["databases"][0];
  CHECK(d["name"] == "fig11-3d");
  CHECK(d["mode"] == "probability");
  CHECK(d["running"] == false);
  CHECK(d["code_version"] == db_scalar(db, "SELECT code_version FROM sweep"));
  CHECK(d["progress"]["cells"] == 3);
  CHECK(d["progress"]["settled"] == 3);
  REQUIRE(d["matrices"].size() == 1);
  int runs = 0;
  for (const auto& [id, cell] : d["cells"].items()) {
    CHECK(cell["runs"].size() ==
          std::stoul(db_scalar(db, "SELECT COUNT(*) FROM runs WHERE cell_id = " + id)));
    for (const json& run : cell["runs"]) {
      ++runs;
      const std::string run_id = std::to_string(run["id"].get<long>());
      const json& curve = d["curves"][run_id];
      // Thinned to the page's budget, the first and last stored points kept.
      CHECK(curve.size() <= 120);
      CHECK(curve.size() >= 2);
      CHECK(curve.back()[0].get<double>() ==
            Approx(std::stod(db_scalar(db, "SELECT MAX(t) FROM curves WHERE run_id = " + run_id)))
                .margin(1e-4));
      CHECK(curve.back()[1].get<double>() ==
            Approx(std::stod(db_scalar(db, "SELECT fraction FROM curves WHERE run_id = " + run_id +
                                               " ORDER BY t DESC LIMIT 1")))
                .margin(1e-4));
      CHECK(curve.front()[0].get<double>() ==
            Approx(std::stod(db_scalar(db, "SELECT MIN(t) FROM curves WHERE run_id = " + run_id)))
                .margin(1e-4));
    }
  }
  CHECK(runs == std::stoi(db_scalar(db, "SELECT COUNT(*) FROM runs")));
  // The matrix cell's P(total) is the runs' k/n.
  const json& cell2 = d["matrices"][0]["cells"][0][2];
  CHECK(cell2["id"] == 2);
  CHECK(cell2["p"].get<double>() ==
        Approx(std::stod(db_scalar(db, "SELECT AVG(flow = 'total') FROM runs WHERE cell_id = 2")))
            .margin(1e-3));
  fs::remove_all(out);
}

TEST_CASE("report keeps a description that holds </script> inside the data", "[cli][report]") {
  const std::string dir = fresh_dir("script");
  const std::string db = dir + "/copy.sqlite";
  fs::copy_file(kResults + "fig11-3d.sqlite", db);
  exec_sql(db,
           "UPDATE sweep SET definition = json_set(definition, '$.description', "
           "'a </script><script>alert(1)</script> & <b>')");
  const CommandResult r = run_hopperflow("report --db " + db + " --out " + dir + "/page");
  INFO(r.all());
  REQUIRE(r.status == 0);
  const std::string page = read_file(dir + "/page/index.html");
  CHECK(count(page, "</script>") == 3);
  CHECK(page_data(page)["databases"][0]["description"] ==
        "a </script><script>alert(1)</script> & <b>");
  fs::remove_all(dir);
}

TEST_CASE("report --runs links the files of a run --out folder to the run it reproduces",
          "[cli][report]") {
  const std::string dir = fresh_dir("runs");
  const std::string db = kResults + "fig11-3d.sqlite";
  // The scene of cell 1's run of seed 3 (its axis values, f and seed), as `run --out` records it.
  json scene = json::parse(db_scalar(db, "SELECT params FROM cells WHERE cell_id = 1"));
  scene["f"] = std::stod(db_scalar(db, "SELECT f FROM runs WHERE cell_id = 1 AND seed = 3"));
  scene["seed"] = 3;
  scene["dim"] = 3;
  fs::create_directories(dir + "/runs/one");
  std::ofstream(dir + "/runs/one/result.json")
      << json{{"scene", scene}, {"result", json::object()}}.dump();
  std::ofstream(dir + "/runs/one/snapshot_0.300.png") << "png";
  std::ofstream(dir + "/runs/one/snapshot_0.300_force_bands.csv") << "csv";
  std::ofstream(dir + "/runs/one/notes.txt") << "not linked";
  const CommandResult r =
      run_hopperflow("report --db " + db + " --out " + dir + "/page --runs " + dir + "/runs");
  INFO(r.all());
  REQUIRE(r.status == 0);
  const json d = page_data(read_file(dir + "/page/index.html"))["databases"][0];
  int linked = 0;
  for (const auto& [id, cell] : d["cells"].items())
    for (const json& run : cell["runs"]) {
      if (id == "1" && run["seed"] == 3) {
        REQUIRE(run["files"].size() == 2);
        CHECK(run["files"][0]["name"] == "snapshot_0.300.png");
        CHECK(run["files"][0]["href"] == "../runs/one/snapshot_0.300.png");
        CHECK(run["files"][1]["href"] == "../runs/one/snapshot_0.300_force_bands.csv");
      }
      linked += static_cast<int>(run["files"].size());
    }
  CHECK(linked == 2);  // no other run matches
  CHECK(run_hopperflow("report --db " + db + " --out " + dir + "/page --runs " + dir + "/none")
            .status == 2);
  fs::remove_all(dir);
}

TEST_CASE("report refuses a bad --db or --out with exit 2 naming it, and leaves the old page whole",
          "[cli][report][errors]") {
  const std::string dir = fresh_dir("errors");
  const std::string out = dir + "/page";
  const std::string good = kResults + "fig11-3d.sqlite";
  REQUIRE(run_hopperflow("report --db " + good + " --out " + out).status == 0);
  const std::string before = read_file(out + "/index.html");

  std::ofstream(dir + "/text.sqlite") << "not a database\n";
  const std::string newer = dir + "/newer.sqlite";
  fs::copy_file(good, newer);
  exec_sql(newer, "PRAGMA user_version = 99");
  const std::string nosweep = dir + "/nosweep.sqlite";
  exec_sql(nosweep, "CREATE TABLE t (x)");
  for (const std::string& bad : {dir + "/missing.sqlite", dir + "/text.sqlite", newer, nosweep}) {
    // The bad database after a good one: nothing is written, the old page stays.
    const CommandResult r = run_hopperflow("report --db " + good + " " + bad + " --out " + out);
    INFO(bad << ": " << r.all());
    CHECK(r.status == 2);
    CHECK(r.err.find("--db") != std::string::npos);
    CHECK(r.err.find(bad) != std::string::npos);
    CHECK(read_file(out + "/index.html") == before);
    int files = 0;
    for ([[maybe_unused]] const auto& e : fs::directory_iterator(out)) ++files;
    CHECK(files == 1);  // no temporary left behind
  }
  const CommandResult unwritable =
      run_hopperflow("report --db " + good + " --out /proc/hopperflow-report");
  CHECK(unwritable.status == 2);
  CHECK(unwritable.err.find("--out") != std::string::npos);
  CHECK(run_hopperflow("report --db " + good + " --out " + out + " --refresh 0").status == 2);
  fs::remove_all(dir);
}
