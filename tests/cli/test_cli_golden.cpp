// Golden files: every committed table regenerates byte for byte from its database, so a change
// in how the tables map stored runs to classes and notation (sweeps/table.cpp) cannot pass
// unnoticed.
#include <catch2/catch.hpp>
#include <cmath>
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

TEST_CASE("the committed CSV and LaTeX tables regenerate byte for byte from their databases",
          "[cli][golden]") {
  // results/NAME.csv and NAME.tex beside NAME.sqlite (a statistical, a bisection and a
  // probability sweep): the other formats' content, not only their exit status.
  int compared = 0;
  for (const auto& entry : fs::directory_iterator(fs::path(HOPPERFLOW_SOURCE_DIR) / "results")) {
    if (entry.path().extension() != ".sqlite") continue;
    for (const std::string format : {"csv", "tex"}) {
      fs::path committed_file = entry.path();
      committed_file.replace_extension("." + format);
      if (!fs::exists(committed_file)) continue;
      std::ifstream in(committed_file);
      std::stringstream committed;
      committed << in.rdbuf();
      const CommandResult table =
          run_hopperflow("table --db " + entry.path().string() + " --format " + format);
      INFO(committed_file.string() << "\n" << table.err);
      REQUIRE(table.status == 0);
      CHECK(table.out == committed.str());
      ++compared;
    }
  }
  CHECK(compared >= 6);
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

TEST_CASE("the paper's values are placed among our packings' bisections as the rule says",
          "[cli][golden][agreement]") {
  // SPEC section 4: each paper value against the bisections of 16 of our packings. Two cells
  // counted here from the runs' cells directly: B = 14 D, h = 0 (paper 60-70: midpoint 65) and
  // B = 12 D, h = 6 D (paper 60-70).
  const std::string db =
      std::string(HOPPERFLOW_SOURCE_DIR) + "/results/table4-2d-bisection16.sqlite";
  const CommandResult table = run_hopperflow("table --db " + db);
  REQUIRE(table.status == 0);
  auto percentile = [&](int B, int h) {
    const std::string where = " FROM cells WHERE B = " + std::to_string(B) +
                              " AND h = " + std::to_string(h) + " AND status = 'done'";
    const double n = std::stod(db_scalar(db, "SELECT COUNT(*)" + where));
    const double below = std::stod(
        db_scalar(db, "SELECT COUNT(*)" + where +
                          " AND (kind = 'zero' OR (kind = 'bracket' AND (f_lo + f_hi) / 2 < 65))"));
    const double at = std::stod(db_scalar(
        db, "SELECT COUNT(*)" + where + " AND kind = 'bracket' AND (f_lo + f_hi) / 2 = 65"));
    return static_cast<int>(std::lround(100.0 * (below + 0.5 * at) / n));
  };
  const std::string b14 = "| 14 | pct " + std::to_string(percentile(14, 0)) + ": ";
  const std::string b12 = "pct " + std::to_string(percentile(12, 6)) + ": ";
  CHECK_THAT(table.out, Catch::Contains(b14) && Catch::Contains(b12));
  CHECK_THAT(table.out, Catch::Contains(" of 14 paper values lie in the central 90 %"));
  // The overlap rule is gone: no statistical table counts agreement.
  const CommandResult statistical = run_hopperflow(
      "table --db " + std::string(HOPPERFLOW_SOURCE_DIR) + "/results/v1/table4-2d.sqlite");
  REQUIRE(statistical.status == 0);
  CHECK_THAT(statistical.out, !Catch::Contains("agree"));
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

TEST_CASE("REPRODUCTION.md's summary regenerates byte for byte from the databases",
          "[cli][golden][summary]") {
  const fs::path root(HOPPERFLOW_SOURCE_DIR);
  std::ifstream in(root / "results" / "REPRODUCTION.md");
  std::stringstream committed;
  committed << in.rdbuf();
  const CommandResult summary = run_hopperflow(
      "study summary " + (root / "results" / "summary.json").string() + " --root " + root.string());
  INFO(summary.err);
  REQUIRE(summary.status == 0);
  CHECK_THAT(summary.out, Catch::StartsWith("| claim | paper says |"));
  const std::string between = "<!-- summary:begin -->\n" + summary.out + "<!-- summary:end -->";
  CHECK_THAT(committed.str(), Catch::Contains(between));
}

TEST_CASE("a claim the databases cannot answer is refused, naming the claim and the field",
          "[cli][summary]") {
  const fs::path root(HOPPERFLOW_SOURCE_DIR);
  const std::string claims = (fs::temp_directory_path() / "hopperflow_bad_claims.json").string();
  auto refused = [&](const std::string& json, const std::string& field) {
    std::ofstream(claims) << json;
    const CommandResult r = run_hopperflow("study summary " + claims + " --root " + root.string());
    INFO(json << "\n" << r.err);
    CHECK(r.status == 2);
    CHECK_THAT(r.err, Catch::Contains(field));
    CHECK(r.out.empty());
  };
  refused(R"({"claims": [{"claim": "c", "paper": "p", "rule": "guess"}]})", "claims[0].rule");
  refused(R"({"claims": [{"claim": "c", "paper": "p", "rule": "outcome",
             "db": "results/nothing.sqlite", "cells": [{"params": {}, "expect": "total"}]}]})",
          "claims[0].db");
  refused(R"({"claims": [{"claim": "c", "paper": "p", "rule": "outcome",
             "db": "results/calibration-2d.sqlite",
             "cells": [{"params": {"B": 18}, "expect": "total"}]}]})",
          "claims[0].cells[0].params");
  refused(R"({"claims": [{"claim": "c", "paper": "p", "rule": "outcome",
             "db": "results/calibration-2d.sqlite",
             "cells": [{"params": {"B": 18, "cohesion_range": 0.01875}, "expect": "flows"}]}]})",
          "claims[0].cells[0].expect");
  refused(R"({"claims": [{"claim": "c", "paper": "p", "rule": "protocol",
             "db": "results/calibration-2d.sqlite"}]})",
          "claims[0].db");
}

TEST_CASE("the ground truth's block coverage regenerates byte for byte from its two databases",
          "[cli][golden][groundtruth]") {
  const fs::path results = fs::path(HOPPERFLOW_SOURCE_DIR) / "results";
  std::ifstream in(results / "bench" / "groundtruth.md");
  std::stringstream committed;
  committed << in.rdbuf();
  const CommandResult bench =
      run_hopperflow("bench groundtruth " + (results / "groundtruth-2d-b12h6.sqlite").string() +
                     " " + (results / "groundtruth-2d-b10h3.sqlite").string());
  INFO(bench.err);
  REQUIRE(bench.status == 0);
  CHECK(bench.out == committed.str());
  // Only a dense probability sweep is a ground truth.
  const CommandResult refused =
      run_hopperflow("bench groundtruth " + (results / "table4-2d-bisection16.sqlite").string());
  CHECK(refused.status == 2);
  CHECK_THAT(refused.err, Catch::Contains("no probability sweep"));
  CHECK(refused.out.empty());
}
