// `hopperflow bench` as a user meets it: the options that decide what a benchmark measures.
#include <array>
#include <catch2/catch.hpp>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>

#include "dem/pair_lanes.hpp"
#include "run_command.hpp"

namespace {
const std::string scenes = " --scenes " HOPPERFLOW_SOURCE_DIR "/sweeps/scenes";

nlohmann::json read_json(const std::filesystem::path& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}
}  // namespace

// A heap fill is in long before the poured rows' t_open, so bench scaling keeps a t_open the
// command line gives; without one it sizes t_open for the rows (at least the scene's 0.15 s), and
// the table counts the settled bed's contacts.
TEST_CASE(
    "bench scaling keeps an explicit t_open, sizes one for the rows otherwise, counts contacts",
    "[cli][bench]") {
  const std::filesystem::path dir = scratch_dir() / "scaling_t_open";
  const std::string args = "bench scaling --sizes 300 --threads 1 --steps 20 --repeat 1" + scenes +
                           " --set fill_placement=heap --out " + dir.string();
  const CommandResult given = run_hopperflow(args + " --set t_open=0.02");
  REQUIRE(given.status == 0);
  CHECK(given.err.find("filling to t_open = 0.020 s") != std::string::npos);
  const nlohmann::json sizes = read_json(dir / "scaling.json")["sizes"];
  REQUIRE(sizes.size() == 1);
  CHECK(sizes[0]["t_open"].get<double>() == 0.02);
  CHECK(sizes[0]["N"].get<int>() == 300);  // a heap fill of 300 is in within 20 ms

  const CommandResult sized = run_hopperflow(args);
  REQUIRE(sized.status == 0);
  const nlohmann::json settled = read_json(dir / "scaling.json")["sizes"][0];
  const double floor = settled["t_open"].get<double>();
  CHECK(floor >= 0.15);
  // The settled bed's contacts: a coordination number of 2-8 (each pair counted once); the pairs
  // within reach include them (a settled cohesive bed of 300 has none apart within the range).
  const double touching = settled["pairs_touching_per_particle"].get<double>();
  CHECK(touching > 1.0);
  CHECK(touching < 4.0);
  CHECK(settled["pairs_within_reach_per_particle"].get<double>() >= touching);
  std::array<char, 32> shown{};
  std::snprintf(shown.data(), shown.size(), "t_open = %.3f s", floor);
  CHECK(sized.err.find(shown.data()) != std::string::npos);
  std::filesystem::remove_all(dir);
}

// bench profile prints, besides the phases, how far apart in the particle arrays a pair's two
// particles lie: the median and the 99th percentile of |j - i|, each at least 1 (a pair is two
// particles), the median no larger than the percentile, both under N.
TEST_CASE("bench profile prints the pairs' index distance of the filled bed", "[cli][bench]") {
  const CommandResult r =
      run_hopperflow("bench profile --dims 3 --threads 1 --steps 20 --repeat 1" + scenes +
                     " --set N=300 --set fill_placement=heap --set t_open=0.02");
  REQUIRE(r.status == 0);
  const std::regex line(R"(index distance \|j - i\| at t_open \(the particles' order in memory\): )"
                        R"(median (\d+), 99th percentile (\d+)\.)");
  std::smatch m;
  REQUIRE(std::regex_search(r.out, m, line));
  const long median = std::stol(m[1].str()), p99 = std::stol(m[2].str());
  CHECK(median >= 1);
  CHECK(median <= p99);
  CHECK(p99 < 300);
}

// bench footprint lays copies of one bed side by side without joining them: every copy count has
// the bed's pairs per particle (a copy touching or overlapping another would add pairs), and the
// kernels' final positions agree to the bit (the lanes where this processor has them), with the
// caches evicted before every step as without; the load-latency chase visits every line.
TEST_CASE("bench footprint keeps the bed's pairs at every copy count", "[cli][bench]") {
  const std::filesystem::path dir = scratch_dir() / "footprint";
  const std::string kernels =
      hopperflow::dem::pair_lanes_supported() ? " --kernels scalar lanes" : " --kernels scalar";
  const CommandResult r =
      run_hopperflow("bench footprint --copies 1 3 --steps 20 --repeat 1 --evict 1" + scenes +
                     kernels + " --set N=300 --set W=3 --set t_open=0.02 --out " + dir.string());
  REQUIRE(r.status == 0);
  const nlohmann::json doc = read_json(dir / "footprint.json");
  CHECK(doc["particles_per_copy"].get<int>() == 300);
  CHECK(doc["same_in_every_column"].get<bool>());
  CHECK(doc["evict_mb"].get<int>() == 1);
  const nlohmann::json& rows = doc["rows"];
  REQUIRE(rows.size() == 2);
  CHECK(rows[0]["entries_per_particle"].get<double>() > 1.0);
  CHECK(rows[0]["within_reach_per_particle"].get<double>() > 1.0);  // the law runs
  CHECK(rows[1]["entries_per_particle"] == rows[0]["entries_per_particle"]);
  CHECK(rows[1]["within_reach_per_particle"] == rows[0]["within_reach_per_particle"]);
  CHECK(rows[1]["scalar"].size() == 1);
  CHECK(rows[1]["scalar_evicted"].size() == 1);
  CHECK(rows[1]["step_data_mb"].get<double>() > rows[0]["step_data_mb"].get<double>());
  // The latency chase goes once through every line of each buffer, and its loads take time.
  const nlohmann::json& latency = doc["load_latency"];
  REQUIRE(latency.size() == 6);
  for (const nlohmann::json& l : latency) {
    CHECK(l["lines_one_lap_visits"] == l["lines"]);
    CHECK(l["ns"].get<double>() > 0.0);
  }
  std::filesystem::remove_all(dir);
}
