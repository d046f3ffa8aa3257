// One home for every scene default: dem::Scene. The schema's "default"s, the JSON edge and the
// System a run builds must all say what Scene says, and the derived rules (k_t, mu_wall, skin) must
// hold for a Scene made in C++ as for one read from JSON.
#include <catch2/catch.hpp>
#include <cmath>
#include <nlohmann/json.hpp>

#include "dem/hopper.hpp"
#include "dem/scene.hpp"
#include "io/scene_json.hpp"
#include "io/schemas.hpp"

using hopperflow::dem::Scene;
using nlohmann::json;

namespace {

bool same(const json& a, const json& b) {
  if (a.is_number() && b.is_number()) {
    const double x = a.get<double>(), y = b.get<double>();
    return std::abs(x - y) <= 1e-12 * std::max(1.0, std::abs(y));
  }
  return a == b;
}

}  // namespace

TEST_CASE("the scene schema's defaults are dem::Scene's, field for field",
          "[io][scene][defaults]") {
  const json schema = json::parse(hopperflow::io::embedded_schemas().at("scene.schema.json"));
  const json written = hopperflow::io::scene_to_json(Scene{});
  int checked = 0;
  for (const auto& [name, property] : schema["properties"].items()) {
    if (name == "name" || name == "description") continue;
    INFO(name);
    REQUIRE(property.contains("default"));  // every field of a scene has one, in the schema too
    if (name == "k_t" || name == "mu_wall" || name == "skin") {
      CHECK(property["default"].is_null());  // derived: null in the schema, unset in Scene
      continue;
    }
    if (name == "vibrator_rest") {  // written only when not the default (sweep hashes)
      CHECK(property["default"] == hopperflow::dem::to_string(Scene{}.vibrator_rest));
      continue;
    }
    REQUIRE(written.contains(name));
    CHECK(same(property["default"], written[name]));
    ++checked;
  }
  CHECK(checked >= 35);
  for (const auto& [name, value] : written.items()) {
    INFO(name << " is written but has no schema entry");
    CHECK(schema["properties"].contains(name));
  }
  // Read back from an empty document, the JSON edge gives Scene{}'s resolved fields.
  const json empty_read =
      hopperflow::io::scene_to_json(hopperflow::io::scene_from_json(json::object(), "test"));
  CHECK(empty_read == written);
}

TEST_CASE("k_t and mu_wall follow k_n and mu unless set, in C++ as from JSON",
          "[io][scene][defaults]") {
  Scene s;
  s.k_n = 20.0;
  s.mu = 0.3;
  CHECK(s.tangential_stiffness() == 2.0 / 7.0 * 20.0);
  CHECK(s.wall_friction() == 0.3);
  const auto set = hopperflow::dem::system_settings(s);
  CHECK(set.particle_law.k_t == 2.0 / 7.0 * 20.0);
  CHECK(set.wall_law.k_t == 2.0 / 7.0 * 20.0);
  CHECK(set.wall_law.mu == 0.3);
  CHECK(set.wall_law.k_na == 0.0);
  CHECK(set.skin == s.neighbour_skin());
  s.k_t = 1.5;
  s.mu_wall = 0.2;
  CHECK(hopperflow::dem::system_settings(s).particle_law.k_t == 1.5);
  CHECK(hopperflow::dem::system_settings(s).wall_law.mu == 0.2);

  const Scene from_json = hopperflow::io::scene_from_json({{"k_n", 20.0}, {"mu", 0.3}}, "test");
  CHECK(from_json.tangential_stiffness() == 2.0 / 7.0 * 20.0);
  CHECK(from_json.wall_friction() == 0.3);
  const Scene explicit_null =
      hopperflow::io::scene_from_json({{"k_t", nullptr}, {"k_n", 20.0}}, "test");
  CHECK(explicit_null.tangential_stiffness() == 2.0 / 7.0 * 20.0);
}

TEST_CASE("the skin is 0.2 D unless set, 0.05 D in 3D from kSmallSkinFromN particles",
          "[io][scene][defaults]") {
  using hopperflow::dem::kSmallSkinFromN;
  Scene s;
  const double D = s.d_max;
  CHECK(s.neighbour_skin() == 0.2 * D);
  s.N = 4 * kSmallSkinFromN;  // a large 2D bed keeps the default: the rule was measured in 3D
  CHECK(s.neighbour_skin() == 0.2 * D);
  s.dim = 3;
  s.N = kSmallSkinFromN - 1;
  CHECK(s.neighbour_skin() == 0.2 * D);
  s.N = kSmallSkinFromN;  // follows N when N changes after the scene was made
  CHECK(s.neighbour_skin() == 0.05 * D);
  CHECK(hopperflow::dem::system_settings(s).skin == 0.05 * D);
  s.skin = 0.3 * D;  // a given skin is kept whatever N
  CHECK(s.neighbour_skin() == 0.3 * D);
  CHECK(hopperflow::dem::system_settings(s).skin == 0.3 * D);

  // From JSON: in D, null or absent for the rule; the echo gives the skin resolved, so a
  // stored scene reads back as the same scene, and the paper's slabs (2500 and 5000 particles,
  // whose databases are committed) keep 0.2 D.
  const json large{{"dim", 3}, {"N", kSmallSkinFromN}, {"W", 10}};
  CHECK(hopperflow::io::scene_from_json(large, "test").neighbour_skin() == 0.05 * D);
  json given = large;
  given["skin"] = 0.4;
  CHECK(hopperflow::io::scene_from_json(given, "test").neighbour_skin() == Approx(0.4 * D));
  given["skin"] = nullptr;
  CHECK(hopperflow::io::scene_from_json(given, "test").neighbour_skin() == 0.05 * D);
  const json echo = hopperflow::io::scene_to_json(hopperflow::io::scene_from_json(large, "test"));
  CHECK(echo["skin"] == 0.05);
  CHECK(hopperflow::io::scene_to_json(hopperflow::io::scene_from_json(echo, "test")) == echo);
  for (int n : {2500, 5000}) {
    INFO("N = " << n);
    const json slab{{"dim", 3}, {"N", n}, {"W", 10}};
    CHECK(hopperflow::io::scene_to_json(hopperflow::io::scene_from_json(slab, "test"))["skin"] ==
          0.2);
  }
  given["skin"] = 0.0;
  CHECK_THROWS_WITH(hopperflow::io::scene_from_json(given, "test"), Catch::Contains("skin"));
}
