#include "sweeps/sweep_spec.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>

#include "common/input_error.hpp"
#include "io/scene_json.hpp"
#include "io/schemas.hpp"
#include "sweeps/protocol.hpp"

namespace hopperflow::sweeps {

using nlohmann::json;

std::string fnv1a_hex(const std::string& text) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ull;
  }
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

const char* to_string(FcritMethod m) {
  return m == FcritMethod::bisection ? "bisection" : "statistical";
}

std::string value_key(const json& v) {
  if (v.is_boolean()) return v.get<bool>() ? "true" : "false";
  if (v.is_number_integer()) return std::to_string(v.get<long long>());
  if (v.is_number()) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.10g", v.get<double>());
    return buf;
  }
  return v.dump();
}

SweepSpec load_sweep(const std::string& path) {
  const json doc = io::read_json_file(path, "SWEEP");
  const std::string dir = std::filesystem::path(path).parent_path().string();
  return sweep_from_json(doc, path + ":", dir.empty() ? "." : dir);
}

namespace {

// The base scene, inlined (a file name is read from beside the sweep), with "set" applied: the
// stored definition is self-contained.
json base_scene(const json& doc, const std::string& source, const std::string& base_dir) {
  json scene = doc["scene"];
  if (scene.is_string()) {
    const std::string p = (std::filesystem::path(base_dir) / scene.get<std::string>()).string();
    scene = io::read_json_file(p, source + "/scene");
    if (!scene.is_object())
      throw InputError(source + "/scene", "'" + p + "' is not a scene object");
  }
  const json set = doc.value("set", json::object());
  for (const auto& [k, v] : set.items()) scene[k] = v;
  return scene;
}

// The axes in file order, each a list of values or a range from, to, step.
std::vector<Axis> read_axes(const json& axes, Mode mode, const std::string& source) {
  std::vector<Axis> out;
  for (const auto& [name, spec] : axes.items()) {
    Axis a;
    a.name = name;
    const std::string where = source + "/axes/" + name;
    if (spec.is_array()) {
      a.values.assign(spec.begin(), spec.end());
    } else {
      const double from = spec["from"], to = spec["to"], step = spec["step"];
      if (to < from) throw InputError(where + "/to", "must be >= from");
      const long n = std::lround(std::floor((to - from) / step + 1e-9)) + 1;
      if (n > 100000) throw InputError(where, "more than 100000 values");
      for (long k = 0; k < n; ++k) a.values.push_back(from + k * step);
    }
    if (mode == Mode::fcrit && is_frequency_axis(name))
      throw InputError(where, name +
                                  " sets f, which fcrit mode searches; use mode grid or "
                                  "probability to list it");
    if (is_frequency_axis(name))
      for (const Axis& other : out)
        if (is_frequency_axis(other.name))
          throw InputError(where, "sets f, as axis " + other.name + " does: give one of f, " +
                                      kGammaAxis + " and " + kSpeedAxis);
    if (name == kGammaAxis || name == kSpeedAxis)
      for (std::size_t k = 0; k < a.values.size(); ++k)
        if (!(a.values[k].is_number() && a.values[k].get<double>() >= 0.0))
          throw InputError(where + "/" + std::to_string(k), "must be a number >= 0");
    out.push_back(std::move(a));
  }
  return out;
}

// A Gamma or v axis's value turned into the scene's f (Hz), at the scene's A and g.
double frequency_of(const std::string& axis, double value, const dem::Scene& s,
                    const std::string& where) {
  if (!(s.vibrators && s.A > 0.0))
    throw InputError(where + "/A", "must be > 0 (with vibrators) for an axis " + axis +
                                       ", which sets f from the amplitude");
  const double w = axis == kGammaAxis ? std::sqrt(value * s.g / s.A) : value / s.A;
  return w / (2.0 * std::numbers::pi);
}

// "fcrit": the method and its settings, each method refusing the other's.
void read_fcrit(const json& doc, const std::string& source, SweepSpec& s) {
  const json fc = doc.value("fcrit", json::object());
  s.method = fc.value("method", std::string("statistical")) == "bisection"
                 ? FcritMethod::bisection
                 : FcritMethod::statistical;
  s.fcrit.f_max = fc.value("f_max", s.fcrit.f_max);
  s.fcrit.tolerance = fc.value("tolerance", s.fcrit.tolerance);
  s.fcrit.check_above = fc.value("check_above", s.fcrit.check_above);
  s.fcrit.slow_factor = fc.value("slow_factor", s.fcrit.slow_factor);
  if (s.fcrit.tolerance >= s.fcrit.f_max)
    throw InputError(source + "/fcrit/tolerance", "must be below f_max");
  StatisticalSettings& st = s.statistical;
  st.replicates = fc.value("replicates", st.replicates);
  st.level = fc.value("level", st.level);
  st.confidence = fc.value("confidence", st.confidence);
  st.ci_width = fc.value("ci_width", st.ci_width);
  st.p_width = fc.value("p_width", st.p_width);
  st.max_runs = fc.value("max_runs", st.max_runs);
  const std::string target = fc.value("target", std::string(to_string(st.target)));
  st.target = target == "f_crit"  ? Target::f_crit
              : target == "P_max" ? Target::p_max
                                  : Target::f_on;
  if (s.method == FcritMethod::bisection) {
    for (const char* k :
         {"replicates", "level", "confidence", "target", "ci_width", "p_width", "max_runs"})
      if (fc.contains(k))
        throw InputError(source + "/fcrit/" + k,
                         "is a setting of method statistical, not bisection");
  } else {
    if (fc.contains("check_above"))
      throw InputError(source + "/fcrit/check_above",
                       "is a setting of method bisection, not statistical");
    if (st.max_runs < 2 * st.replicates)
      throw InputError(source + "/fcrit/max_runs",
                       "must be at least 2 x replicates (" + std::to_string(2 * st.replicates) +
                           "): f = 0 and f_max take replicates runs each");
  }
}

// "probability", which only mode probability takes (and which takes no "fcrit").
void read_probability(const json& doc, const std::string& source, SweepSpec& s) {
  const json pr = doc.value("probability", json::object());
  if (!pr.empty() && s.mode != Mode::probability)
    throw InputError(source + "/probability", "is a setting of mode probability");
  if (doc.contains("fcrit") && s.mode == Mode::probability)
    throw InputError(source + "/fcrit", "is a setting of mode fcrit, not probability");
  s.probability.replicates = pr.value("replicates", s.probability.replicates);
  s.probability.confidence = pr.value("confidence", s.probability.confidence);
}

// "table": the axes of the rows and of the columns, each one of the sweep's.
void read_table(const json& doc, const std::string& source, SweepSpec& s) {
  const json table = doc.value("table", json::object());
  s.rows = table.value("rows", std::string("B"));
  s.columns = table.value("columns", std::string("h"));
  auto has_axis = [&](const std::string& n) {
    for (const Axis& a : s.axes)
      if (a.name == n) return true;
    return false;
  };
  if (!has_axis(s.rows))
    throw InputError(source + "/table/rows", "'" + s.rows + "' is not an axis");
  if (!has_axis(s.columns))
    throw InputError(source + "/table/columns", "'" + s.columns + "' is not an axis");
}

// The definition as stored: the base scene inlined, and the settings resolved, so a stored
// definition never depends on this program's defaults.
json stored_definition(const json& doc, const json& scene, const SweepSpec& s,
                       int search_version = kSearchVersion) {
  json d = doc;
  d["scene"] = scene;
  d.erase("set");
  if (s.mode == Mode::fcrit) {
    const StatisticalSettings& st = s.statistical;
    json& f = d["fcrit"];
    f = {{"method", to_string(s.method)},
         {"f_max", s.fcrit.f_max},
         {"tolerance", s.fcrit.tolerance},
         {"slow_factor", s.fcrit.slow_factor}};
    if (s.method == FcritMethod::bisection) {
      f["check_above"] = s.fcrit.check_above;
    } else {
      f["replicates"] = st.replicates, f["level"] = st.level, f["confidence"] = st.confidence;
      f["ci_width"] = st.ci_width, f["max_runs"] = st.max_runs;
      if (search_version >= 2) {
        f["search"] = search_version;
        f["target"] = to_string(st.target), f["p_width"] = st.p_width;
      }
    }
  }
  if (s.mode == Mode::probability)
    d["probability"] = {{"replicates", s.probability.replicates},
                        {"confidence", s.probability.confidence}};
  d["thresholds"] = {{"none", s.thresholds.none}, {"total", s.thresholds.total}};
  return d;
}

// Validates every cell now, so a bad sweep fails before anything runs, and hashes what defines
// the runs: the resolved settings and every cell's resolved scene (so a changed default of this
// program is another sweep); names, notes, the table layout, the paper's values and the
// stress-arc settings can change without invalidating a database.
std::string runs_hash(const SweepSpec& s, int physics_version, int search_version) {
  const std::vector<Cell> cells = expand(s);
  json runs_part = search_version == kSearchVersion
                       ? s.definition
                       : stored_definition(s.definition, s.definition["scene"], s, search_version);
  for (const char* k : {"name", "description", "table", "arc", "paper", "scene"})
    runs_part.erase(k);
  std::string text = "physics " + std::to_string(physics_version) + "\n";
  text.append(runs_part.dump());
  for (const Cell& c : cells) {
    text.push_back('\n');
    text.append(io::scene_to_json(c.scene).dump());
  }
  return fnv1a_hex(text);
}

}  // namespace

SweepSpec sweep_from_json(const json& doc, const std::string& source, const std::string& base_dir) {
  io::validate(doc, "sweep.schema.json", source);
  SweepSpec s;
  s.name = doc.value("name", std::string("sweep"));
  const json scene = base_scene(doc, source, base_dir);
  s.base_scene = scene;
  s.mode = doc["mode"] == "grid"          ? Mode::grid
           : doc["mode"] == "probability" ? Mode::probability
                                          : Mode::fcrit;
  s.axes = read_axes(doc["axes"], s.mode, source);
  read_fcrit(doc, source, s);
  read_probability(doc, source, s);
  const json th = doc.value("thresholds", json::object());
  s.thresholds.none = th.value("none", s.thresholds.none);
  s.thresholds.total = th.value("total", s.thresholds.total);
  if (!(s.thresholds.none < s.thresholds.total))
    throw InputError(source + "/thresholds", "none must be below total");
  read_table(doc, source, s);
  const json arc = doc.value("arc", json::object());
  s.arc.B_crit = arc.value("B_crit", s.arc.B_crit);
  if (arc.contains("packing")) s.arc.packing = arc["packing"].get<double>();
  if (arc.contains("phi_w_deg")) s.arc.phi_w_deg = arc["phi_w_deg"].get<double>();
  const json paper = doc.value("paper", json::object());
  for (const auto& [row, cols] : paper.items())
    for (const auto& [col, text] : cols.items()) {
      s.paper[row][col] = text.get<std::string>();
      if (!read_paper_value(s.paper[row][col]))
        throw InputError(source + "/paper/" + row + "/" + col,
                         "'" + s.paper[row][col] +
                             "' is not in the paper's notation: 0, lo\u2013hi (Hz, lo <= hi) "
                             "with an optional \", cF\", or \u221e(F)");
    }
  s.definition = stored_definition(doc, scene, s);
  s.hash = runs_hash(s, dem::kPhysicsVersion, kSearchVersion);  // validates every cell
  return s;
}

Provenance provenance_of(const SweepSpec& spec, const std::string& hash) {
  const bool statistical = spec.mode == Mode::fcrit && spec.method == FcritMethod::statistical;
  for (int v = dem::kPhysicsVersion; v >= 1; --v)
    for (int search = kSearchVersion; search >= (statistical ? 1 : kSearchVersion); --search)
      if (runs_hash(spec, v, search) == hash) return {v, search};
  return {};
}

int physics_version_of(const SweepSpec& spec, const std::string& hash) {
  return provenance_of(spec, hash).physics;
}

std::string hash_mismatch(const SweepSpec& spec, const std::string& held) {
  if (held == spec.hash) return "";
  const Provenance p = provenance_of(spec, held);
  if (p.physics > 0 && p.physics < dem::kPhysicsVersion)
    return "holds this sweep as physics version " + std::to_string(p.physics) +
           " of the engine ran it; this engine is version " + std::to_string(dem::kPhysicsVersion) +
           " and computes its runs differently (docs/dem.md: a rerun makes other runs)";
  if (p.physics > 0)
    return "holds this sweep as version " + std::to_string(p.search) +
           " of the statistical search chose its runs; this engine's search is version " +
           std::to_string(kSearchVersion) +
           " and asks for other runs (docs/statistics.md: a rerun makes other runs)";
  return "holds another sweep (hash " + held + "; this sweep's is " + spec.hash +
         "), a changed definition";
}

std::vector<Cell> expand(const SweepSpec& s) {
  std::size_t total = 1;
  for (const Axis& a : s.axes) total *= a.values.size();
  if (total > 1000000) throw InputError("axes", "more than a million cells");
  std::vector<Cell> cells;
  cells.reserve(total);
  for (std::size_t k = 0; k < total; ++k) {
    Cell c;
    c.index = static_cast<int>(k);
    json scene = s.base_scene;
    std::size_t rest = k;
    std::vector<std::size_t> pick(s.axes.size());
    for (std::size_t a = s.axes.size(); a-- > 0;) {
      pick[a] = rest % s.axes[a].values.size();
      rest /= s.axes[a].values.size();
    }
    std::string frequency_axis;
    for (std::size_t a = 0; a < s.axes.size(); ++a) {
      const json& v = s.axes[a].values[pick[a]];
      c.params[s.axes[a].name] = v;
      if (s.axes[a].name == kGammaAxis || s.axes[a].name == kSpeedAxis)
        frequency_axis = s.axes[a].name;
      else
        scene[s.axes[a].name] = v;
    }
    if (s.mode == Mode::fcrit) scene["f"] = s.fcrit.f_max;  // validate at the highest frequency
    std::string where = "cell";
    for (const auto& [n, v] : c.params.items()) where += " " + n + "=" + value_key(v);
    const std::string source = "axes (" + where + "): scene";
    if (const dem::Scene defaults;
        s.mode == Mode::fcrit &&
        scene.value("t_vib", defaults.t_vib) >= scene.value("t_end", defaults.t_end))
      throw InputError(source + "/t_vib",
                       "must be below t_end in fcrit mode: vibration must start");
    try {
      if (!frequency_axis.empty()) {
        const dem::Scene at = io::scene_from_json(scene, source);
        scene["f"] =
            frequency_of(frequency_axis, c.params[frequency_axis].get<double>(), at, source);
      }
      c.scene = io::scene_from_json(scene, source);
      // Past the total threshold (and t90) the run's class and its table entry cannot change.
      c.scene.stop_fraction = std::max(0.9, s.thresholds.total);
    } catch (const InputError& e) {
      // Schema errors already carry the source; physical checks name only the field.
      const std::string field =
          e.field().rfind(source, 0) == 0 ? e.field() : source + "/" + e.field();
      throw InputError(field, std::string(e.what()).substr(e.field().size() + 2));
    }
    cells.push_back(std::move(c));
  }
  return cells;
}

}  // namespace hopperflow::sweeps
