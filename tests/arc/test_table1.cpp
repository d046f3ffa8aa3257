// Table 1 reproduction against the paper and against independently computed reference values.
#include <catch2/catch.hpp>
#include <fstream>
#include <nlohmann/json.hpp>

#include "arc/table1.hpp"

using namespace hopperflow::arc;

// The passive row is the calibration: rho g H / T is fitted so that it lands on the paper's arch,
// so this checks the fit, not the model. The model's results are the vibrated rows, below.
TEST_CASE("the fit of rho g H / T puts the passive arch (the calibration) on the paper's",
          "[arc][table1]") {
  const Table1Result r = reproduce_table1();
  const auto passive = std::find_if(r.rows.begin(), r.rows.end(), [](const Table1Row& row) {
    return row.paper.name == "passive";
  });
  REQUIRE(passive != r.rows.end());
  CHECK(passive->x == Approx(0.193).margin(1e-6));
  CHECK(passive->outlet == Approx(0.386).margin(2e-6));
}

TEST_CASE("Table 1 rows equal the independent eq 8 integration in tests/data", "[arc][table1]") {
  // tests/data/table1_reference.json comes from tools/reference/table1_reference.py: a Python
  // RK4 integration of eq 8 (not the closed form) with its own bisection fit.
  std::ifstream in(HOPPERFLOW_TEST_DATA "/table1_reference.json");
  REQUIRE(in);
  const nlohmann::json ref = nlohmann::json::parse(in);
  const Table1Result r = reproduce_table1();
  CHECK(r.rho_g_H_over_T == Approx(ref["rho_g_H_over_T"].get<double>()).epsilon(1e-4));
  int compared = 0;
  for (const auto& row : ref["rows"]) {
    const std::string name = row["name"];
    for (const Table1Row& ours : r.rows)
      if (ours.paper.name == name) {
        INFO(name);
        CHECK(ours.x == Approx(row["x"].get<double>()).margin(2e-5));
        ++compared;
      }
  }
  CHECK(compared == 5);
}

TEST_CASE("Table 1's vibrated rows: vib1, vib3 and vib4 within 0.01 of the paper, vib2 above it",
          "[arc][table1]") {
  int vibrated = 0;
  for (const Table1Row& row : reproduce_table1().rows) {
    if (row.paper.name.rfind("vib", 0) != 0) continue;  // active and the calibration row
    ++vibrated;
    INFO(row.paper.name << " ours " << row.x << " paper " << row.paper.paper_x);
    if (row.paper.name == "vib2") {
      // The documented deviation (docs/continuum.md): our arch 0.03 higher than the paper's.
      CHECK(row.x - row.paper.paper_x > 0.02);
      CHECK(row.x - row.paper.paper_x < 0.04);
    } else {
      CHECK(std::abs(row.x - row.paper.paper_x) < 0.01);
    }
  }
  CHECK(vibrated == 4);
}
