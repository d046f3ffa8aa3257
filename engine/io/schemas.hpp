// JSON input at the edge of the program: parsing files and validating them against the schemas
// in schemas/ (embedded at build time), with errors that name the JSON path and the rule.
#pragma once

#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

namespace hopperflow::io {

// File name (e.g. "scene.schema.json") -> schema text.
const std::map<std::string, std::string_view>& embedded_schemas();

// Reads and parses a JSON file; throws InputError naming the file on failure.
nlohmann::json read_json_file(const std::string& path, const std::string& field);

// Validates `doc` against the embedded schema `schema_name`; throws InputError whose field is the
// JSON pointer of the first offending value (e.g. "/axes/B/2") and whose rule is the schema's.
void validate(const nlohmann::json& doc, const std::string& schema_name, const std::string& source);

}  // namespace hopperflow::io
