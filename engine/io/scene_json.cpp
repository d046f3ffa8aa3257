#include "io/scene_json.hpp"

#include <cmath>
#include <numbers>

#include "common/input_error.hpp"
#include "io/schemas.hpp"

namespace hopperflow::io {
namespace {

using nlohmann::json;
constexpr double kDeg = std::numbers::pi / 180.0;

// Fields whose JSON value is in D; all but the last (skin, optional) default to a length.
const char* const kLengthsInD[] = {"B", "W", "wall_height",  "R_vib",
                                   "A", "h", "remove_below", "skin"};

}  // namespace

bool is_length_in_D(const std::string& field) {
  for (const char* n : kLengthsInD)
    if (field == n) return true;
  return false;
}

json apply_overrides(json doc, const std::vector<std::string>& sets) {
  for (const std::string& s : sets) {
    const auto eq = s.find('=');
    if (eq == std::string::npos || eq == 0)
      throw InputError("--set", "expects NAME=VALUE, got '" + s + "'");
    const std::string name = s.substr(0, eq), value = s.substr(eq + 1);
    json v;
    try {
      v = json::parse(value);
    } catch (const json::parse_error&) {
      v = value;
    }
    doc[name] = v;
  }
  return doc;
}

dem::Scene scene_from_json(const json& doc, const std::string& source) {
  validate(doc, "scene.schema.json", source);
  dem::Scene s;
  auto num = [&](const char* key, auto& out) {  // double, or std::optional<double> (derived)
    if (doc.contains(key) && !doc[key].is_null()) out = doc[key].get<double>();
  };
  if (doc.contains("dim")) s.dim = doc["dim"].get<int>();
  if (doc.contains("N")) s.N = doc["N"].get<int>();
  if (doc.contains("seed")) s.seed = doc["seed"].get<std::uint64_t>();
  if (doc.contains("alpha_deg")) s.alpha = doc["alpha_deg"].get<double>() * kDeg;
  num("d_mean", s.d_mean);
  num("d_sigma", s.d_sigma);
  num("d_min", s.d_min);
  num("d_max", s.d_max);
  num("rho", s.rho);
  num("k_n", s.k_n);
  num("k_na", s.k_na);
  num("cohesion_range", s.cohesion_range);
  num("c_n", s.c_n);
  num("k_t", s.k_t);
  num("mu", s.mu);
  num("mu_wall", s.mu_wall);
  if (doc.contains("vibrators")) s.vibrators = doc["vibrators"].get<bool>();
  num("f", s.f);
  num("t_open", s.t_open);
  num("t_vib", s.t_vib);
  num("t_end", s.t_end);
  num("dt", s.dt);
  num("g", s.g);
  num("overlap_limit", s.overlap_limit);
  num("curve_interval", s.curve_interval);
  num("count_interval", s.count_interval);
  num("fill_speed", s.fill_speed);
  num("fill_interval", s.fill_interval);
  num("stop_fraction", s.stop_fraction);
  if (doc.contains("fill_placement"))
    s.fill_placement =
        doc["fill_placement"] == "heap" ? dem::FillPlacement::heap : dem::FillPlacement::top;
  if (doc.contains("vibrator_rest"))
    s.vibrator_rest =
        doc["vibrator_rest"] == "flush" ? dem::VibratorRest::flush : dem::VibratorRest::protruding;
  if (doc.contains("force_dt")) s.force_dt = doc["force_dt"].get<bool>();
  // Lengths in D: default values are the struct's (in m) divided by the default D.
  const double D = s.d_max;
  double* targets[] = {&s.B, &s.W, &s.wall_height, &s.R_vib, &s.A, &s.h, &s.remove_below};
  static_assert(std::size(targets) + 1 == std::size(kLengthsInD));
  const dem::Scene defaults;
  for (std::size_t k = 0; k < std::size(targets); ++k) {
    double in_D = *targets[k] / defaults.d_max;
    num(kLengthsInD[k], in_D);
    *targets[k] = in_D * D;
  }
  num("skin", s.skin);  // unset: neighbour_skin()
  if (s.skin) *s.skin *= D;
  dem::validate(s);
  return s;
}

json scene_to_json(const dem::Scene& s) {
  const double D = s.d_max;
  json doc{{"dim", s.dim},
           {"N", s.N},
           {"seed", s.seed},
           {"alpha_deg", s.alpha / kDeg},
           {"B", s.B / D},
           {"W", s.W / D},
           {"wall_height", s.wall_height / D},
           {"d_mean", s.d_mean},
           {"d_sigma", s.d_sigma},
           {"d_min", s.d_min},
           {"d_max", s.d_max},
           {"rho", s.rho},
           {"k_n", s.k_n},
           {"k_na", s.k_na},
           {"cohesion_range", s.cohesion_range},
           {"c_n", s.c_n},
           {"k_t", s.tangential_stiffness()},
           {"mu", s.mu},
           {"mu_wall", s.wall_friction()},
           {"vibrators", s.vibrators},
           {"R_vib", s.R_vib / D},
           {"A", s.A / D},
           {"f", s.f},
           {"h", s.h / D},
           {"t_open", s.t_open},
           {"t_vib", s.t_vib},
           {"t_end", s.t_end},
           {"dt", s.dt},
           {"g", s.g},
           {"skin", s.neighbour_skin() / D},
           {"overlap_limit", s.overlap_limit},
           {"remove_below", s.remove_below / D},
           {"curve_interval", s.curve_interval},
           {"count_interval", s.count_interval},
           {"fill_speed", s.fill_speed},
           {"fill_interval", s.fill_interval},
           {"fill_placement", dem::to_string(s.fill_placement)},
           {"stop_fraction", s.stop_fraction},
           {"force_dt", s.force_dt}};
  // Written only when it is not SPEC's reading, so that every scene (and so every sweep hash)
  // made before the field existed resolves to the same text.
  if (s.vibrator_rest != dem::VibratorRest::protruding)
    doc["vibrator_rest"] = dem::to_string(s.vibrator_rest);
  return doc;
}

}  // namespace hopperflow::io
