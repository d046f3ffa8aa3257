// The SQLite record: what goes in comes out, once.
#include <catch2/catch.hpp>
#include <filesystem>

#include "scratch.hpp"
#include "sweeps/run_record.hpp"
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
  CHECK(run->flow == FlowClass::partial);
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

TEST_CASE("every column of a run is read back as written, and its curve", "[sweeps][store]") {
  const std::string path = fresh_temp_db("store_columns");
  const SweepSpec spec = sweep_from_json(json::parse(R"({
      "scene": {"N": 50, "t_open": 0.02, "t_vib": 0.03, "t_end": 0.05, "wall_height": 12},
      "axes": {"B": [10], "h": [3]}, "mode": "fcrit"})"),
                                         "t:", ".");
  hopperflow::dem::RunResult r;  // every field a column takes, none at its default
  r.status = hopperflow::dem::RunStatus::escaped;
  r.diagnostic = "2 particle(s) left the hopper";
  r.discharged_fraction = 0.625;
  r.t10 = 0.011, r.t50 = 0.021, r.t90 = 0.031;
  r.max_overlap_ratio = 0.0275;
  r.N = 48;
  r.fill_settled = false;
  r.steps = 12345;
  r.wall_seconds = 3.25;
  r.escaped = 2;
  r.stopped_early = true;
  r.gamma = 0.5, r.peak_speed = 0.0125, r.cycles = 4.5;
  r.shared_fill_seconds = 1.5;
  r.made_shared_fill = true;
  r.curve = {{0.0, 0.0, 1e-12}, {0.001, 0.25, 2e-12}, {0.002, 0.625, 3e-12}};
  const json params{{"B", 10}, {"f", 70}};
  {
    Store store(path);
    store.attach(spec, expand(spec), "test");
    store.add_run(0, 70.0, 7, params, r, FlowClass::partial, "v-test");
  }
  const Store store(path, true);
  const auto run = store.find_run(0, 70.0, 7);
  REQUIRE(run.has_value());
  const StoredRun& s = *run;
  // One check per column of sweeps/run_record.hpp: a column added there fails the count below
  // until it is checked here.
  CHECK(s.run_id == 1);
  CHECK(s.cell == 0);
  CHECK(s.f == 70.0);
  CHECK(s.seed == 7);
  CHECK(json::parse(s.params) == params);
  CHECK(s.status == hopperflow::dem::RunStatus::escaped);
  CHECK(s.diagnostic == r.diagnostic);
  CHECK(s.flow == FlowClass::partial);
  CHECK(s.fraction == 0.625);
  CHECK(s.t10 == r.t10);
  CHECK(s.t50 == r.t50);
  CHECK(s.t90 == r.t90);
  CHECK(s.max_overlap == 0.0275);
  CHECK(s.N == 48);
  CHECK_FALSE(s.fill_settled);
  CHECK(s.steps == 12345);
  CHECK(s.wall_seconds == 3.25);
  CHECK(s.code_version == "v-test");
  CHECK(s.finished_at.size() == 20);  // 2026-12-25T06:00:00Z
  CHECK(s.escaped == 2);
  CHECK(s.stopped_early);
  CHECK(s.gamma == 0.5);
  CHECK(s.peak_speed == 0.0125);
  CHECK(s.cycles == 4.5);
  CHECK(s.fill_seconds == 1.5);
  CHECK(s.fill_made);
  CHECK(run_columns().size() == 26);
  CHECK(s.ended == 0.002);  // not a column: the curve's last point
  const auto curve = store.curve(s.run_id);
  REQUIRE(curve.size() == r.curve.size());
  for (std::size_t k = 0; k < curve.size(); ++k) {
    CHECK(curve[k].t == r.curve[k].t);
    CHECK(curve[k].fraction == r.curve[k].fraction);
  }
}
