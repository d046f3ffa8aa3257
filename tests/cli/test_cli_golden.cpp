// Golden files: every committed table regenerates byte for byte from its database, so a change
// in how the tables map stored runs to classes and notation (sweeps/table.cpp) cannot pass
// unnoticed.
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "db_query.hpp"
#include "run_command.hpp"

namespace fs = std::filesystem;

TEST_CASE("every committed results table regenerates byte for byte from its database",
          "[cli][golden]") {
  int compared = 0;
  for (const auto& entry :
       fs::recursive_directory_iterator(fs::path(HOPPERFLOW_SOURCE_DIR) / "results")) {
    if (entry.path().extension() != ".sqlite") continue;
    fs::path md = entry.path();
    md.replace_extension(".md");
    if (!fs::exists(md)) continue;
    std::ifstream in(md);
    std::stringstream committed;
    committed << in.rdbuf();
    const CommandResult table = run_hopperflow("table --db " + entry.path().string());
    INFO(entry.path().string() << "\n" << table.err);
    REQUIRE(table.status == 0);
    CHECK(table.out == committed.str());
    ++compared;
  }
  CHECK(compared >= 9);
}

TEST_CASE(
    "every committed results database holds its sweep file's sweep, at the physics version that "
    "made it",
    "[cli][golden][hash]") {
  // tools/reproduce reruns a database whose stored hash differs from its sweep file's, so a
  // change that alters how unchanged scenes resolve (a new field written at its default, a moved
  // default) would silently cost the whole study. A database of an earlier physics version is
  // still its sweep's (the hash under that version agrees), and is named so.
  const fs::path root(HOPPERFLOW_SOURCE_DIR);
  int checked = 0;
  for (const auto& entry : fs::directory_iterator(root / "results")) {
    if (entry.path().extension() != ".sqlite") continue;
    const std::string name = entry.path().stem().string();
    const fs::path sweep = root / "sweeps" / (name + ".json");
    if (!fs::exists(sweep)) continue;
    const CommandResult plan =
        run_hopperflow("sweep " + sweep.string() + " --plan --db " + entry.path().string());
    REQUIRE(plan.status == 0);
    INFO(name << "\n" << plan.out.substr(plan.out.rfind("database")));
    CHECK_THAT(plan.out, Catch::Contains(": holds this sweep"));
    ++checked;
  }
  CHECK(checked >= 22);
}

TEST_CASE("the agreement with the paper is counted cell by cell as the rule says",
          "[cli][golden][agreement]") {
  // The statistical Table 4 of physics version 1, counted by hand in its day: the paper's bracket
  // overlaps our interval, 0 reached by our interval, infinity(F) reached past F. Six of 14:
  // B = 18 D at h = 0; B = 14 D at h = 3, 6, 9 D; B = 12 D at h = 12 D; B = 10 D at h = 9 D.
  const std::string db = std::string(HOPPERFLOW_SOURCE_DIR) + "/results/v1/table4-2d.sqlite";
  const CommandResult table = run_hopperflow("table --db " + db);
  REQUIRE(table.status == 0);
  CHECK_THAT(table.out, Catch::Contains("**6 of 14 paper cells agree**"));
  CHECK_THAT(table.out,
             Catch::Contains("| 18 | yes |  |  |  |  |\n| 14 | no | yes | yes | yes |  |\n"
                             "| 12 | no | no | no | no | yes |\n| 10 | no | no | no | yes |  |\n"));
}

TEST_CASE("the collapse study's tables regenerate byte for byte from its three databases",
          "[cli][golden][collapse]") {
  const fs::path results = fs::path(HOPPERFLOW_SOURCE_DIR) / "results";
  std::string dbs;
  for (const char* a : {"0.15", "0.3", "0.6"})
    dbs += " " + (results / ("collapse-2d-a" + std::string(a) + ".sqlite")).string();
  const CommandResult study = run_hopperflow("study collapse" + dbs);
  INFO(study.err);
  REQUIRE(study.status == 0);
  std::ifstream in(results / "collapse-2d.md");
  std::stringstream committed;
  committed << in.rdbuf();
  CHECK(study.out == committed.str());
  // It read all three amplitudes at every cell (the columns of the matched tables).
  CHECK_THAT(study.out, Catch::Contains("| Γ | A = 0.15 D | A = 0.3 D | A = 0.6 D |"));
}

TEST_CASE("the collapse study refuses a database that is not a probability sweep",
          "[cli][collapse]") {
  const fs::path results = fs::path(HOPPERFLOW_SOURCE_DIR) / "results";
  const CommandResult wrong =
      run_hopperflow("study collapse " + (results / "table4-2d.sqlite").string());
  CHECK(wrong.status == 2);
  CHECK_THAT(wrong.err, Catch::Contains("is not a probability sweep"));
  CHECK(wrong.out.empty());
}
