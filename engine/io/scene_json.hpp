// Scenes in and out of JSON (schemas/scene.schema.json). Lengths of the hopper, orifice,
// vibrators and amplitude are in D (the largest particle diameter) in JSON and SI in dem::Scene.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "dem/scene.hpp"

namespace hopperflow::io {

// Applies NAME=VALUE overrides to a scene document; VALUE is read as JSON (a number, true,
// false or null), anything else as a string (which the schema then refuses with the field named).
nlohmann::json apply_overrides(nlohmann::json doc, const std::vector<std::string>& sets);

// Validates against the schema (errors name the JSON path, prefixed by `source`) and converts;
// then dem::validate checks what a schema cannot (d_min <= d_mean <= d_max, A < R_vib, dt, ...).
dem::Scene scene_from_json(const nlohmann::json& doc, const std::string& source);

// The scene as JSON in the schema's units (D for lengths): every field, defaults filled in, except
// vibrator_rest, written only when it is not SPEC's "protruding" (so that scenes, and the sweep
// hashes made of them, read as they did before the field existed).
nlohmann::json scene_to_json(const dem::Scene& scene);

// Whether a scene field is a length given in D in JSON (B, h, A, R_vib, W, ...).
bool is_length_in_D(const std::string& field);

}  // namespace hopperflow::io
