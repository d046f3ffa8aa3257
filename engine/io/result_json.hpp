// A DEM run's result as JSON (the object `hopperflow run` prints).
#pragma once

#include <nlohmann/json.hpp>

#include "dem/run_result.hpp"

namespace hopperflow::io {

// Every scalar of the result; t10/t50/t90 are null if not reached. The curve is left out.
nlohmann::json result_json(const dem::RunResult& r);

}  // namespace hopperflow::io
