// The `hopperflow arc` commands as a user meets them: exit status, output and error messages.
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "run_command.hpp"

namespace {
const std::string data = HOPPERFLOW_TEST_DATA "/arc/";
}

TEST_CASE("hopperflow --help answers and exits 0", "[cli]") {
  const CommandResult r = run_hopperflow("--help");
  CHECK(r.status == 0);
  CHECK_THAT(r.out,
             Catch::Contains("arc") && Catch::Contains("run") && Catch::Contains("Exit status"));
  CHECK(run_hopperflow("arc predict --help").status == 0);
}

TEST_CASE("arc table1 --format json has the paper's rows", "[cli][table1]") {
  const CommandResult r = run_hopperflow("arc table1 --format json");
  REQUIRE(r.status == 0);
  const auto j = nlohmann::json::parse(r.out);
  REQUIRE(j["rows"].size() == 6);
  for (const auto& row : j["rows"]) {
    CHECK(row.contains("name"));
    CHECK(row["x"].is_number());
    CHECK(row["outlet"].is_number());
    CHECK(row["paper_x"].is_number());
  }
  // The passive row is the calibration (rho g H / T fitted to it), the others results.
  CHECK(j["rows"][1]["name"] == "passive");
  CHECK(j["rows"][1]["x"].get<double>() == Approx(0.193).margin(0.001));
  CHECK(j["rows"][2]["name"] == "vib1");
  CHECK(j["rows"][2]["x"].get<double>() == Approx(0.1556).margin(1e-4));
}

TEST_CASE("arc table1 prints markdown and csv", "[cli][table1]") {
  const CommandResult md = run_hopperflow("arc table1");
  CHECK(md.status == 0);
  CHECK_THAT(md.out, Catch::Contains("| vib2 |"));
  const CommandResult csv = run_hopperflow("arc table1 --format csv");
  CHECK(csv.status == 0);
  CHECK_THAT(csv.out, Catch::StartsWith("name,vibrated_from,vibrated_to,x,paper_x"));
  CHECK(run_hopperflow("arc table1 --format xml").status == 2);
}

TEST_CASE("arc predict reads a wedge from JSON", "[cli][predict]") {
  const CommandResult r =
      run_hopperflow("arc predict --format json --input " + data + "table1-vib1.json");
  REQUIRE(r.status == 0);
  const auto j = nlohmann::json::parse(r.out);
  CHECK(j["x_crit_unvibrated_m"].get<double>() == Approx(0.193).margin(2e-4));
  CHECK(j["x_crit_vibrated_m"].get<double>() == Approx(0.1556).margin(2e-4));
}

TEST_CASE("arc predict --dem prints a (B, h) matrix", "[cli][predict]") {
  const CommandResult r = run_hopperflow("arc predict --dem --B 10,18 --h 0,6 --format json");
  REQUIRE(r.status == 0);
  const auto j = nlohmann::json::parse(r.out);
  CHECK(j["cells"].size() == 4);
  CHECK(j["cells"][2]["flows_unvibrated"] == true);  // B = 18 D is the calibration outlet
}

TEST_CASE("arc predict refuses bad input with exit 2 and the field named",
          "[cli][predict][errors]") {
  struct Case {
    std::string args, expect;
  };
  const std::vector<Case> cases{
      {"--input " + data + "non-numeric.json", "/alpha_deg"},
      {"--input " + data + "rough-wall.json", "phi_w: must not exceed phi"},
      {"--input " + data + "section-outside.json", "vibrated[0]: must lie inside the hopper"},
      {"--input " + data + "alpha-90.json", "/alpha_deg"},
      {"--input " + data + "truncated.json", "not valid JSON"},
      {"--input " + data + "missing-file.json", "cannot open"},
      {"--alpha 45 --phi 28 --phi-w 29 --T 2500 --rho-b 800 --H 1", "phi_w"},
      {"--alpha 95 --phi 28 --T 2500 --rho-b 800 --H 1", "alpha"},
      {"--alpha 45 --phi 28 --T 2500 --rho-b 800 --H 1 --vib 0.5:2", "inside the hopper"},
      {"--alpha 45 --phi 28 --T 2500 --rho-b 800 --H 1 --vib half", "--vib"},
      {"--alpha 45 --phi 28 --T abc --rho-b 800 --H 1", "--T"},
      {"--alpha 45 --phi 28 --rho-b 800 --H 1", "--critical-outlet"},
      {"--dem --A 2", "A"},
  };
  for (const Case& c : cases) {
    const CommandResult r = run_hopperflow("arc predict " + c.args);
    INFO(c.args << "\n" << r.all());
    CHECK(r.status == 2);
    CHECK_THAT(r.err, Catch::Contains(c.expect));
  }
}

TEST_CASE("an output folder that cannot be made is bad input for every command that writes one",
          "[cli][errors]") {
  // /proc refuses new folders even to root: every command must say so with exit 2, not fail.
  const std::string scene = HOPPERFLOW_SOURCE_DIR "/sweeps/scenes/paper-2d.json";
  for (const std::string& args :
       {std::string("arc profile --out /proc/hopperflow-out"),
        "run " + scene + " --set N=60 --set t_end=0.06 --out /proc/hopperflow-out"}) {
    const CommandResult r = run_hopperflow(args);
    INFO(args << "\n" << r.all());
    CHECK(r.status == 2);
    CHECK_THAT(r.err, Catch::Contains("--out: cannot create folder '/proc/hopperflow-out'"));
  }
}
