// A sweep definition (schemas/sweep.schema.json) turned into plain data, and its expansion into
// cells: every combination of the axes' values, each with its validated scene.
#pragma once

#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "dem/scene.hpp"
#include "sweeps/bisection.hpp"
#include "sweeps/statistical.hpp"

namespace hopperflow::sweeps {

// fcrit: the critical frequency of each cell; grid: one run per cell; probability: P(total) of
// each cell at its own frequency over replicate seeds.
enum class Mode { fcrit, grid, probability };

struct ProbabilitySettings {
  int replicates = 16;      // seeds per cell (replicate r uses seed base + r, its own fill)
  double confidence = 0.9;  // of the Clopper-Pearson interval of P(total)
};

// How fcrit mode finds f_crit (SPEC section 4): one seed bisected in the paper's notation, or
// replicate seeds, P(total | f) and an interval (docs/statistics.md).
enum class FcritMethod { bisection, statistical };
const char* to_string(FcritMethod m);

// Axes that set the vibration frequency f in grid and probability modes: f itself, the
// intensity Gamma = A (2 pi f)^2 / g, or the peak surface speed v = 2 pi A f (m/s), each at the
// cell's A and g. A sweep has at most one of them.
inline constexpr const char* kGammaAxis = "Gamma";
inline constexpr const char* kSpeedAxis = "v";
inline bool is_frequency_axis(const std::string& name) {
  return name == "f" || name == kGammaAxis || name == kSpeedAxis;
}

struct Axis {
  std::string name;
  std::vector<nlohmann::json> values;  // in scene units (lengths in D)
};

struct ArcSettings {
  double B_crit = 18.0;             // D
  std::optional<double> packing;    // solid fraction of the fill
  std::optional<double> phi_w_deg;  // degrees
};

struct SweepSpec {
  std::string name;
  nlohmann::json definition;  // the whole sweep with the base scene inlined: what is stored
  // FNV-1a 64, hex, of what defines the runs: the definition with every fcrit and threshold
  // setting resolved, and every cell's scene with every field after defaults.
  std::string hash;
  nlohmann::json base_scene;  // scene document after "set"
  std::vector<Axis> axes;     // in file order; the cell index runs over them, last fastest
  Mode mode = Mode::fcrit;
  FcritSettings fcrit;
  FcritMethod method = FcritMethod::statistical;
  StatisticalSettings statistical;  // method statistical
  ProbabilitySettings probability;  // mode probability
  Thresholds thresholds;
  std::string rows = "B", columns = "h";
  ArcSettings arc;
  std::map<std::string, std::map<std::string, std::string>> paper;  // row -> column -> text
};

// The json member's default constructor is noexcept (so is this struct's) but delegates to
// basic_json(value_t), whose JSON_THROW for an impossible case bugprone-exception-escape follows:
// a false positive, which nlohmann marks on its own constructor the same way.
// NOLINTNEXTLINE(bugprone-exception-escape): nlohmann::json's default constructor, see above
struct Cell {
  int index = 0;
  nlohmann::json params;  // axis name -> value, in scene units
  dem::Scene scene;       // validated; in fcrit mode its f is set per probe
};

// Reads, validates (schema, then meaning) and resolves a sweep file. Errors name the JSON path:
// "table4.json:/axes/B/2: ...". Every cell's scene is validated too, so a bad sweep fails before
// anything runs or any database is touched.
SweepSpec load_sweep(const std::string& path);

// The version of the statistical search (sweeps/statistical.hpp) whose runs this engine asks
// for: 1 the logistic search, 2 the onset model's, 3 the same asking P0 as well as the plateau
// whether vibration has an effect. A statistical sweep's definition stores it.
inline constexpr int kSearchVersion = 3;

// The physics version and search version under which a sweep's runs have a hash; {0, 0} if none:
// another sweep.
struct Provenance {
  int physics = 0, search = 0;
};
Provenance provenance_of(const SweepSpec& spec, const std::string& hash);

// The physics version (dem::kPhysicsVersion or an earlier one) under which this sweep's runs
// have the hash `hash`; 0 if none: another sweep. A database made by an earlier engine holds
// the same definition, but its runs are not what this engine computes.
int physics_version_of(const SweepSpec& spec, const std::string& hash);

// Why a database holding the hash `held` is not this sweep as this engine runs it ("" if it is):
// made by an earlier physics version, or another definition.
std::string hash_mismatch(const SweepSpec& spec, const std::string& held);
SweepSpec sweep_from_json(const nlohmann::json& doc, const std::string& source,
                          const std::string& base_dir);

// Every combination of the axes, validated.
std::vector<Cell> expand(const SweepSpec& spec);

// Canonical text of a number or flag for table keys and labels ("12", "0.3", "true").
std::string value_key(const nlohmann::json& v);

std::string fnv1a_hex(const std::string& text);

}  // namespace hopperflow::sweeps
