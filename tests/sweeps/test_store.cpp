// The SQLite record: what goes in comes out, once.
#include <catch2/catch.hpp>
#include <filesystem>

#include "scratch.hpp"
#include "sweeps/store.hpp"

using namespace hopperflow::sweeps;
using nlohmann::json;

TEST_CASE("store round-trip: definition, cells, runs, curves and f_crit", "[sweeps][store]") {
  const std::string path = fresh_temp_db("store_test");
  const SweepSpec spec = sweep_from_json(json::parse(R"({
      "scene": {"N": 50, "t_open": 0.02, "t_vib": 0.03, "t_end": 0.05, "wall_height": 12},
      "axes": {"B": [10, 12], "h": [3]}, "mode": "fcrit"})"),
                                         "t:", ".");
  const std::vector<Cell> cells = expand(spec);
  {
    Store store(path);
    store.attach(spec, cells, "test");
    CHECK(store.hash() == spec.hash);
    hopperflow::dem::RunResult r;
    r.discharged_fraction = 0.75;
    r.t50 = 0.12;
    r.max_overlap_ratio = 0.02;
    r.N = 50;
    r.steps = 1000;
    r.curve = {{0.0, 0.0, 1e-12}, {0.001, 0.5, 2e-12}};
    store.add_run(1, 70.0, 1, json{{"B", 12}, {"f", 70}}, r, FlowClass::partial, "test");
    store.add_run(1, 70.0, 1, json{{"B", 12}, {"f", 70}}, r, FlowClass::partial,
                  "test");  // kept once
    FcritResult fc;
    fc.kind = FcritResult::bracket;
    fc.lo = 60;
    fc.hi = 70;
    store.finish_cell(1, &fc, 150);
  }
  const Store store(path, true);
  CHECK(store.definition() == spec.definition);
  const auto run = store.find_run(1, 70.0, 1);
  REQUIRE(run.has_value());
  CHECK(run->fraction == 0.75);
  CHECK(run->t50 == Approx(0.12));
  CHECK_FALSE(run->t90.has_value());
  CHECK(run->flow == "partial");
  CHECK(store.runs().size() == 1);
  CHECK_FALSE(store.find_run(0, 70.0, 1).has_value());
  const auto stored = store.cells();
  REQUIRE(stored.size() == 2);
  CHECK_FALSE(stored[0].done);
  CHECK(stored[1].done);
  CHECK(stored[1].f_crit == "60\u201370");
  // Another definition is refused.
  json other = spec.definition;
  other["axes"]["h"] = json::array({6});
  const SweepSpec spec2 = sweep_from_json(other, "t:", ".");
  Store writable(path);
  CHECK_THROWS_WITH(writable.attach(spec2, expand(spec2), "test"),
                    Catch::Contains("another sweep"));
}
