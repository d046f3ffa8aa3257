// Sweep files: expansion of the axes into cells, overrides, ranges.
#include <catch2/catch.hpp>
#include <map>
#include <numbers>

#include "common/input_error.hpp"
#include "io/schemas.hpp"
#include "sweeps/sweep_spec.hpp"

using namespace hopperflow::sweeps;
using nlohmann::json;

namespace {
json base() {
  return json::parse(R"({
    "scene": {"N": 50, "t_open": 0.02, "t_vib": 0.03, "t_end": 0.05, "B": 12, "h": 3, "wall_height": 12},
    "set": {"k_na": 0.1},
    "axes": {"B": [10, 12], "h": {"from": 0, "to": 6, "step": 3}},
    "mode": "fcrit"
  })");
}
}  // namespace

TEST_CASE("axes expand into every combination, the last axis fastest", "[sweeps][spec]") {
  const SweepSpec s = sweep_from_json(base(), "test:", ".");
  const std::vector<Cell> cells = expand(s);
  REQUIRE(cells.size() == 6);
  CHECK(cells[0].params == json({{"B", 10}, {"h", 0.0}}));
  CHECK(cells[1].params["h"] == 3.0);
  CHECK(cells[3].params == json({{"B", 12}, {"h", 0.0}}));
  // Axis values and the base overrides reach the scene, in SI.
  CHECK(cells[4].scene.B == Approx(12e-4));
  CHECK(cells[4].scene.h == Approx(3e-4));
  CHECK(cells[4].scene.k_na == 0.1);
  CHECK(cells[4].scene.N == 50);
}

TEST_CASE("the stored definition inlines the scene and hashes stably", "[sweeps][spec]") {
  const SweepSpec a = sweep_from_json(base(), "test:", ".");
  const SweepSpec b = sweep_from_json(base(), "test:", ".");
  CHECK(a.hash == b.hash);
  CHECK(a.definition["scene"]["k_na"] == 0.1);
  json changed = base();
  changed["axes"]["B"] = json::array({10, 14});
  CHECK(sweep_from_json(changed, "test:", ".").hash != a.hash);
  // The stored definition reloads to the same sweep.
  CHECK(sweep_from_json(a.definition, "db:", ".").hash == a.hash);
}

TEST_CASE("sweep errors name the JSON path", "[sweeps][spec][errors]") {
  json bad = base();
  bad["axes"]["B"] = json::array({10, "wide"});
  CHECK_THROWS_WITH(sweep_from_json(bad, "t:", "."), Catch::Contains("/axes/B"));
  bad = base();
  bad["axes"]["B"] = json::array({10, -2});
  CHECK_THROWS_WITH(sweep_from_json(bad, "t:", "."),
                    Catch::Contains("B=-2") && Catch::Contains("/B"));
  bad = base();
  bad["axes"]["f"] = json::array({10});
  CHECK_THROWS_WITH(sweep_from_json(bad, "t:", "."), Catch::Contains("/axes/f"));
}

TEST_CASE("the sweep hash covers the resolved scene and settings, not the file's text",
          "[sweeps][spec]") {
  const auto spec = [](const std::string& text) {
    return sweep_from_json(nlohmann::json::parse(text), "t:", ".");
  };
  const std::string scene =
      R"("scene": {"N": 50, "t_open": 0.02, "t_vib": 0.03, "t_end": 0.05, "wall_height": 12)";
  const auto plain =
      spec("{" + scene + "}, \"axes\": {\"B\": [10], \"h\": [3]}, \"mode\": \"fcrit\"}");
  // Defaults written out: the same runs, the same sweep.
  const auto explicit_defaults = spec(
      "{" + scene + R"(, "mu": 0.53, "seed": 1}, "axes": {"B": [10], "h": [3]}, "mode": "fcrit",
      "fcrit": {"method": "statistical", "replicates": 8, "level": 0.5}, "thresholds": {"total": 0.9}, "name": "x"})");
  CHECK(plain.hash == explicit_defaults.hash);
  // A value that changes a run, in the scene or in the search, is another sweep.
  CHECK(
      spec("{" + scene + R"(, "mu": 0.5}, "axes": {"B": [10], "h": [3]}, "mode": "fcrit"})").hash !=
      plain.hash);
  CHECK(spec("{" + scene +
             R"(}, "axes": {"B": [10], "h": [3]}, "mode": "fcrit", "fcrit": {"replicates": 4}})")
            .hash != plain.hash);
  CHECK(
      spec(
          "{" + scene +
          R"(}, "axes": {"B": [10], "h": [3]}, "mode": "fcrit", "fcrit": {"method": "bisection"}})")
          .hash != plain.hash);
  // The stored definition is resolved: it names every setting of the search.
  CHECK(plain.definition["fcrit"]["method"] == "statistical");
  CHECK(plain.definition["fcrit"]["replicates"] == 8);
  CHECK(plain.definition["thresholds"]["total"] == 0.9);
}

TEST_CASE("a Gamma or v axis sets each cell's f at its amplitude", "[sweeps][spec][axes]") {
  json doc = base();
  doc["mode"] = "probability";
  doc["axes"] = json::parse(R"({"A": [0.15, 0.6], "Gamma": [0.25, 1]})");
  doc["table"] = json::parse(R"({"rows": "Gamma", "columns": "A"})");
  const std::vector<Cell> g = expand(sweep_from_json(doc, "t:", "."));
  REQUIRE(g.size() == 4);
  for (const Cell& c : g) {
    const double w = 2.0 * std::numbers::pi * c.scene.f;
    CHECK(c.scene.A * w * w / c.scene.g == Approx(c.params["Gamma"].get<double>()).epsilon(1e-12));
  }
  // Quartering A at a fixed Gamma doubles f.
  CHECK(g[0].scene.f == Approx(2.0 * g[2].scene.f).epsilon(1e-12));
  CHECK(g[0].params == json({{"A", 0.15}, {"Gamma", 0.25}}));
  doc["axes"] = json::parse(R"({"A": [0.15, 0.3], "v": [0.012]})");
  doc["table"] = json::parse(R"({"rows": "v", "columns": "A"})");
  const std::vector<Cell> v = expand(sweep_from_json(doc, "t:", "."));
  REQUIRE(v.size() == 2);
  for (const Cell& c : v)
    CHECK(2.0 * std::numbers::pi * c.scene.A * c.scene.f == Approx(0.012).epsilon(1e-12));
  CHECK(v[0].scene.f == Approx(2.0 * v[1].scene.f).epsilon(1e-12));  // half A: twice f
}

TEST_CASE("a frequency axis is refused where f is not the sweep's to set", "[sweeps][spec][axes]") {
  json doc = base();
  doc["axes"]["Gamma"] = json::array({0.5});
  CHECK_THROWS_WITH(sweep_from_json(doc, "t:", "."),
                    Catch::Contains("/axes/Gamma") && Catch::Contains("fcrit mode searches"));
  doc = base();
  doc["mode"] = "grid";
  doc["axes"]["f"] = json::array({10});
  doc["axes"]["v"] = json::array({0.01});
  CHECK_THROWS_WITH(sweep_from_json(doc, "t:", "."),
                    Catch::Contains("/axes/v") && Catch::Contains("as axis f does"));
  doc = base();
  doc["mode"] = "grid";
  doc["axes"]["Gamma"] = json::array({-1});
  CHECK_THROWS_WITH(sweep_from_json(doc, "t:", "."),
                    Catch::Contains("/axes/Gamma/0") && Catch::Contains(">= 0"));
  doc = base();
  doc["mode"] = "grid";
  doc["set"]["A"] = 0;
  doc["axes"]["Gamma"] = json::array({1});
  CHECK_THROWS_WITH(expand(sweep_from_json(doc, "t:", ".")),
                    Catch::Contains("/A") && Catch::Contains("an axis Gamma"));
}

TEST_CASE("the sweep schema's defaults are the ones a sweep file without them gets",
          "[sweeps][spec][defaults]") {
  const json schema = json::parse(hopperflow::io::embedded_schemas().at("sweep.schema.json"));
  const SweepSpec s = sweep_from_json(base(), "t:", ".");
  const std::map<std::string, json> resolved{
      {"fcrit.method", to_string(s.method)},
      {"fcrit.f_max", s.fcrit.f_max},
      {"fcrit.tolerance", s.fcrit.tolerance},
      {"fcrit.check_above", s.fcrit.check_above},
      {"fcrit.slow_factor", s.fcrit.slow_factor},
      {"fcrit.replicates", s.statistical.replicates},
      {"fcrit.level", s.statistical.level},
      {"fcrit.confidence", s.statistical.confidence},
      {"fcrit.target", to_string(s.statistical.target)},
      {"fcrit.ci_width", s.statistical.ci_width},
      {"fcrit.p_width", s.statistical.p_width},
      {"fcrit.max_runs", s.statistical.max_runs},
      {"probability.replicates", s.probability.replicates},
      {"probability.confidence", s.probability.confidence},
      {"thresholds.none", s.thresholds.none},
      {"thresholds.total", s.thresholds.total},
  };
  std::size_t checked = 0;
  for (const char* group : {"fcrit", "probability", "thresholds"})
    for (const auto& [name, property] : schema["properties"][group]["properties"].items()) {
      if (name == "search") continue;  // written by hopperflow into a database, not a setting
      const std::string key = std::string(group) + "." + name;
      INFO(key);
      REQUIRE(property.contains("default"));  // every setting states its default
      REQUIRE(resolved.count(key) == 1);      // and this test knows where it lands
      const json& want = resolved.at(key);
      if (want.is_number())
        CHECK(property["default"].get<double>() == Approx(want.get<double>()).epsilon(1e-12));
      else
        CHECK(property["default"] == want);
      ++checked;
    }
  CHECK(checked == resolved.size());
}
