// `hopperflow run` as a user meets it: the JSON result, the output folder, and bad input.
#include <catch2/catch.hpp>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "run_command.hpp"

namespace {
const std::string scene2d = HOPPERFLOW_SOURCE_DIR "/sweeps/scenes/paper-2d.json";
const std::string quick = " --quiet --set N=60 --set t_open=0.03 --set t_vib=0.04 --set t_end=0.05";
}  // namespace

TEST_CASE("run prints one JSON object with the result fields", "[cli][run]") {
  const CommandResult r = run_hopperflow("run " + scene2d + quick);
  REQUIRE(r.status == 0);
  const auto j = nlohmann::json::parse(r.out);
  for (const char* key : {"discharged_fraction", "t10", "t50", "t90", "max_overlap_ratio", "status",
                          "steps", "particle_steps", "wall_seconds", "ns_per_particle_step"})
    CHECK(j.contains(key));
  CHECK(j["status"] == "ok");
  CHECK(j["steps"].get<long>() > 30000);  // past t_open; it may stop early once all have left
  CHECK(j["steps"].get<long>() <= 50000);
  CHECK(j["N"] == 60);
  // The vibration it ran (f = 70 Hz, A = 0.3 D from t_vib = 0.04 s to its stop).
  const double w = 2.0 * 3.141592653589793 * 70.0;
  CHECK(j["gamma"].get<double>() == Approx(0.3e-4 * w * w / 9.81));
  CHECK(j["peak_speed"].get<double>() == Approx(0.3e-4 * w));
  CHECK(j["cycles"].get<double>() == Approx(70.0 * (j["t_stop"].get<double>() - 0.04)));
}

TEST_CASE("run --out writes the discharge curve, snapshots as PNG and VTK, and the result",
          "[cli][run]") {
  const std::string dir = scratch_dir() / "run_out";
  std::filesystem::remove_all(dir);
  const CommandResult r =
      run_hopperflow("run " + scene2d + quick + " --out " + dir + " --snapshots 0.01,0.03");
  REQUIRE(r.status == 0);
  CHECK(std::filesystem::file_size(dir + "/discharge.csv") > 100);
  CHECK(std::filesystem::exists(dir + "/result.json"));
  CHECK(std::filesystem::exists(dir + "/snapshot_t0.0100.png"));
  CHECK(std::filesystem::exists(dir + "/snapshot_t0.0300.vtk"));
  std::filesystem::remove_all(dir);
}

TEST_CASE("a pair kernel by another name is refused with exit 2 and the variable named",
          "[cli][run][errors]") {
  const CommandResult r = run_hopperflow_with("HOPPERFLOW_PAIR_KERNEL=fast", "run " + scene2d);
  CHECK(r.status == 2);
  CHECK(r.err.find("HOPPERFLOW_PAIR_KERNEL: must be scalar or lanes, not 'fast'") !=
        std::string::npos);
  CHECK(r.out.empty());
  const CommandResult scalar = run_hopperflow_with("HOPPERFLOW_PAIR_KERNEL=scalar", "arc --help");
  CHECK(scalar.status == 0);
}

TEST_CASE("run refuses bad scenes with exit 2 and the field named", "[cli][run][errors]") {
  struct Case {
    std::string args, expect;
  };
  const std::vector<Case> cases{
      {scene2d + " --set B=abc", "/B"},
      {scene2d + " --set B=-3", "/B"},
      {scene2d + " --set frequency=70", "frequency"},
      {scene2d + " --set dt=2e-5", "stability estimate"},
      {scene2d + " --set A=1.5", "A: must be <= R_vib"},
      {scene2d + " --set dim=4", "/dim"},
      {scene2d + " --set N=0", "/N"},
      {scene2d + " --set t_open=0.5", "t_open"},
      {scene2d + " --set d_mean=2e-4", "d_mean"},
      {scene2d + " --set Bogus", "NAME=VALUE"},
      {"/nonexistent/scene.json", "cannot open"},
      {HOPPERFLOW_TEST_DATA "/arc/truncated.json", "not valid JSON"},
      {scene2d + " --snapshots 9", "--snapshots"},
  };
  for (const Case& c : cases) {
    const CommandResult r = run_hopperflow("run " + c.args + " --quiet");
    INFO(c.args << "\n" << r.all());
    CHECK(r.status == 2);
    CHECK_THAT(r.err, Catch::Contains(c.expect));
  }
}
