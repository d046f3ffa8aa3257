// hopperflow arc: the stress-arc continuum model (paper section 2).
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <optional>
#include <sstream>

#include "arc/dem_mapping.hpp"
#include "arc/stress_arc.hpp"
#include "arc/table1.hpp"
#include "command.hpp"
#include "common/format.hpp"
#include "common/wedge_fill.hpp"
#include "dem/scene.hpp"
#include "io/schemas.hpp"
#include "render/line_plot.hpp"
#include "sweeps/sweep_spec.hpp"

namespace hopperflow::cli {
namespace {

using nlohmann::json;
constexpr double kDeg = std::numbers::pi / 180.0;

// ---------------------------------------------------------------- arc table1

std::string section_text(const std::optional<arc::VibratedSection>& s, const std::string& name) {
  if (name == "active") return "all (active)";
  if (!s) return "none";
  return fixed(s->x_bottom, 2) + "-" + fixed(s->x_top, 2);
}

int table1(Format format) {
  const arc::Table1Result r = arc::reproduce_table1();
  if (format == Format::json) {
    json rows = json::array();
    for (const arc::Table1Row& row : r.rows) {
      json j{{"name", row.paper.name},
             {"x", row.x},
             {"outlet", row.outlet},
             {"paper_x", row.paper.paper_x},
             {"paper_outlet", row.paper.paper_outlet},
             {"x_error", row.x - row.paper.paper_x}};
      if (row.paper.vibrated && row.paper.name != "active") {
        j["vibrated_from"] = row.paper.vibrated->x_bottom;
        j["vibrated_to"] = row.paper.vibrated->x_top;
      } else {
        j["vibrated_from"] = nullptr;
        j["vibrated_to"] = nullptr;
      }
      rows.push_back(j);
    }
    json out{{"alpha_deg", 45.0},
             {"phi_deg", 28.0},
             {"phi_w_deg", 17.0},
             {"T_Pa", 2500.0},
             {"rho_g_H_over_T", r.rho_g_H_over_T},
             {"rows", rows}};
    std::cout << out.dump(2) << "\n";
    return 0;
  }
  if (format == Format::csv) {
    std::cout << "name,vibrated_from,vibrated_to,x,paper_x,x_error,outlet,paper_outlet\n";
    for (const arc::Table1Row& row : r.rows) {
      const bool vib = row.paper.vibrated && row.paper.name != "active";
      std::cout << row.paper.name << "," << (vib ? fixed(row.paper.vibrated->x_bottom, 2) : "")
                << "," << (vib ? fixed(row.paper.vibrated->x_top, 2) : "") << "," << fixed(row.x, 4)
                << "," << row.paper.paper_x << "," << fixed(row.x - row.paper.paper_x, 4) << ","
                << fixed(row.outlet, 4) << "," << row.paper.paper_outlet << "\n";
    }
    return 0;
  }
  std::cout << "Table 1: stress-arc critical arches, 45 deg wedge, phi = 28 deg, phi_w = 17 deg, "
               "T = 2500 Pa\n"
            << "(x and outlet normalised by H; rho g H / T fitted to the passive row: "
            << fixed(r.rho_g_H_over_T, 4) << ")\n\n"
            << "| row | vibrated section (x/H) | x (ours) | x (paper) | x error | outlet (ours) | "
               "outlet (paper) |\n"
            << "|---|---|---|---|---|---|---|\n";
  for (const arc::Table1Row& row : r.rows)
    std::cout << "| " << row.paper.name << " | " << section_text(row.paper.vibrated, row.paper.name)
              << " | " << fixed(row.x, 4) << " | " << fixed(row.paper.paper_x, 3) << " | "
              << (row.x - row.paper.paper_x >= 0 ? "+" : "") << fixed(row.x - row.paper.paper_x, 4)
              << " | " << fixed(row.outlet, 4) << " | " << fixed(row.paper.paper_outlet, 3)
              << " |\n";
  return 0;
}

// ---------------------------------------------------------------- arc profile

int profile(const std::string& out_dir, int points) {
  if (points < 10) throw InputError("--points", "must be >= 10");
  make_out_dir(out_dir);
  const arc::Table1Result fit = arc::reproduce_table1();
  std::vector<arc::Table1Case> cases;
  for (const arc::Table1Case& c : arc::table1_cases())
    if (c.name != "active") cases.push_back(c);

  std::vector<std::vector<arc::ProfilePoint>> curves;
  curves.reserve(cases.size());
  const double x_min = 0.02;  // x/H; S of the passive states diverges towards the apex
  for (const arc::Table1Case& c : cases)
    curves.push_back(
        arc::profile(arc::table1_hopper(fit.rho_g_H_over_T, c.vibrated), points, x_min));

  const std::string csv_path = out_dir + "/fig3_profiles.csv";
  std::ostringstream csv;
  csv << "# Stress-arc S(x) for Fig 3 / Table 1: alpha 45 deg, phi 28 deg, phi_w 17 deg, "
         "T 2500 Pa, H 1 m, rho g H / T = "
      << fit.rho_g_H_over_T << "\nx_m";
  for (const arc::Table1Case& c : cases)
    csv << "," << (c.name == "passive" ? "base" : c.name) << "_Pa";
  csv << "\n";
  csv.precision(8);
  for (int i = 0; i < points; ++i) {
    csv << curves[0][i].x;
    for (const auto& curve : curves) csv << "," << curve[i].S;
    csv << "\n";
  }
  write_file(csv_path, csv.str());

  render::LinePlot plot;
  plot.title = "Stress-arc model, Fig 3: 45 deg wedge, phi 28, phi_w 17, T 2500 Pa";
  plot.x_label = "x, height above the apex (m, H = 1)";
  plot.y_label = "S, mean radial stress (Pa)";
  plot.swap_axes = true;
  for (std::size_t k = 0; k < cases.size(); ++k) {
    render::Series s;
    s.label = cases[k].name == "passive" ? "base (passive)" : cases[k].name;
    s.rgb = render::palette(k);
    s.dashed = k > 0 && k % 2 == 0;
    for (const arc::ProfilePoint& p : curves[k]) {
      s.x.push_back(p.x);
      s.y.push_back(p.S);
    }
    plot.series.push_back(std::move(s));
  }
  const std::string png_path = out_dir + "/fig3_profiles.png";
  render::write_png(plot, png_path);
  std::cout << "wrote " << csv_path << "\nwrote " << png_path << "\n";
  return 0;
}

// ---------------------------------------------------------------- arc predict

// DEM mode's defaults are the DEM scene's (dem::Scene, the paper's Table 2), lengths in its D.
const dem::Scene kDemScene{};

struct PredictOptions {
  // General wedge.
  double alpha_deg = 30.0;
  std::optional<double> phi_deg, mu, phi_w_deg, mu_wall;
  std::optional<double> T, critical_outlet;
  double rho_b = 0.0;
  double H = 0.0;
  std::vector<std::string> vib;
  std::string input;  // JSON file (schemas/arc-hopper.schema.json) instead of the options above
  // DEM mapping.
  bool dem = false;
  int dim = kDemScene.dim;
  int N = kDemScene.N;
  double W = kDemScene.W / kDemScene.d_max, B_crit = sweeps::ArcSettings{}.B_crit;
  double R_vib = kDemScene.R_vib / kDemScene.d_max, A = kDemScene.A / kDemScene.d_max;
  double D = kDemScene.d_max, rho_p = kDemScene.rho;
  std::optional<double> packing;
  std::vector<double> B{10, 12, 14, 18}, h{0, 3, 6, 9, 12};
  Format format = Format::md;
};

// phi from --phi (deg) or --mu (phi = atan mu); phi_w likewise, defaulting to phi.
void friction_angles(const PredictOptions& o, double& phi, double& phi_w) {
  if (o.phi_deg && o.mu) throw InputError("--phi", "give either --phi or --mu, not both");
  if (o.phi_w_deg && o.mu_wall)
    throw InputError("--phi-w", "give either --phi-w or --mu-wall, not both");
  if (o.mu && !(*o.mu > 0.0)) throw InputError("--mu", "must be > 0");
  if (o.mu_wall && !(*o.mu_wall >= 0.0)) throw InputError("--mu-wall", "must be >= 0");
  phi = o.phi_deg ? *o.phi_deg * kDeg : std::atan(o.mu.value_or(kDemScene.mu));
  phi_w = o.phi_w_deg ? *o.phi_w_deg * kDeg : o.mu_wall ? std::atan(*o.mu_wall) : phi;
}

arc::VibratedSection parse_section(const std::string& text) {
  const auto colon = text.find(':');
  try {
    if (colon == std::string::npos) throw std::invalid_argument("no colon");
    std::size_t used = 0;
    const double lo = std::stod(text.substr(0, colon), &used);
    if (used != colon) throw std::invalid_argument("trailing");
    const std::string rest = text.substr(colon + 1);
    const double hi = std::stod(rest, &used);
    if (used != rest.size()) throw std::invalid_argument("trailing");
    return {lo, hi};
  } catch (const std::invalid_argument&) {
    throw InputError("--vib", "expects FROM:TO in m above the apex, got '" + text + "'");
  } catch (const std::out_of_range&) {
    throw InputError("--vib", "number out of range in '" + text + "'");
  }
}

// Reads a wedge from a JSON file valid against schemas/arc-hopper.schema.json.
PredictOptions options_from_json(PredictOptions o) {
  const json doc = io::read_json_file(o.input, "--input");
  io::validate(doc, "arc-hopper.schema.json", o.input + ":");
  o.alpha_deg = doc["alpha_deg"];
  o.phi_deg = doc["phi_deg"].get<double>();
  o.mu.reset();
  o.mu_wall.reset();
  o.phi_w_deg.reset();
  if (doc.contains("phi_w_deg")) o.phi_w_deg = doc["phi_w_deg"].get<double>();
  o.T.reset();
  o.critical_outlet.reset();
  if (doc.contains("T_Pa")) o.T = doc["T_Pa"].get<double>();
  if (doc.contains("critical_outlet_m")) o.critical_outlet = doc["critical_outlet_m"].get<double>();
  o.rho_b = doc["rho_b"];
  o.H = doc["H_m"];
  o.vib.clear();
  for (const auto& s : doc.value("vibrated_m", json::array())) {
    std::ostringstream text;
    text.precision(17);
    text << s[0].get<double>() << ":" << s[1].get<double>();
    o.vib.push_back(text.str());
  }
  return o;
}

int predict_wedge(const PredictOptions& o) {
  arc::Hopper h;
  h.wedge.alpha = o.alpha_deg * kDeg;
  h.wedge.H = o.H;
  friction_angles(o, h.material.phi, h.material.phi_w);
  h.material.rho_b = o.rho_b;
  if (o.T.has_value() == o.critical_outlet.has_value())
    throw InputError("--T", "give exactly one of --T (Pa) or --critical-outlet (m) to calibrate T");
  h.material.T = o.T.value_or(1.0);
  arc::validate(h);  // before calibrating, so the message names the input at fault
  if (o.critical_outlet) {
    if (!(*o.critical_outlet > 0.0)) throw InputError("--critical-outlet", "must be > 0 m");
    h.material.T = arc::calibrate_T(h, *o.critical_outlet / (2.0 * std::tan(h.wedge.alpha)));
  }
  const double x_still = arc::critical_x(h);
  for (const std::string& v : o.vib) h.vibrated.push_back(parse_section(v));
  const double x_vib = arc::critical_x(h);
  const double t = 2.0 * std::tan(h.wedge.alpha);
  if (o.format == Format::json) {
    json sections = json::array();
    for (const arc::VibratedSection& s : h.vibrated) sections.push_back({s.x_bottom, s.x_top});
    std::cout << json{{"alpha_deg", o.alpha_deg},
                      {"phi_deg", h.material.phi / kDeg},
                      {"phi_w_deg", h.material.phi_w / kDeg},
                      {"T_Pa", h.material.T},
                      {"rho_b", h.material.rho_b},
                      {"H_m", h.wedge.H},
                      {"vibrated_m", sections},
                      {"x_crit_unvibrated_m", x_still},
                      {"outlet_unvibrated_m", x_still * t},
                      {"x_crit_vibrated_m", x_vib},
                      {"outlet_vibrated_m", x_vib * t}}
                     .dump(2)
              << "\n";
    return 0;
  }
  std::cout << "wedge alpha = " << o.alpha_deg << " deg, H = " << h.wedge.H
            << " m; phi = " << fixed(h.material.phi / kDeg, 2)
            << " deg, phi_w = " << fixed(h.material.phi_w / kDeg, 2)
            << " deg, T = " << fixed(h.material.T, 3) << " Pa, rho_b = " << h.material.rho_b
            << " kg/m^3\n"
            << "unvibrated: critical arch x = " << fixed(x_still, 5)
            << " m, critical outlet = " << fixed(x_still * t, 5) << " m\n";
  if (!h.vibrated.empty())
    std::cout << "vibrated:   critical arch x = " << fixed(x_vib, 5)
              << " m, critical outlet = " << fixed(x_vib * t, 5) << " m\n";
  return 0;
}

// DEM mode's hopper from the options, lengths in D.
arc::DemHopperGeometry dem_geometry(const PredictOptions& o) {
  arc::DemHopperGeometry g;
  g.alpha = o.alpha_deg * kDeg;
  g.dim = o.dim;
  g.N = o.N;
  g.d_mean = kDemScene.d_mean / kDemScene.d_max;
  g.W = o.W;
  g.packing = o.packing.value_or(arc::default_packing(o.dim));
  g.R_vib = o.R_vib;
  g.A = o.A;
  return g;
}

// DEM mode in JSON: the model's inputs and T, then every (B, h) cell's arches and verdicts.
void print_dem_json(const PredictOptions& o, const arc::DemHopperGeometry& g,
                    const arc::DemMaterial& m, double T,
                    const std::vector<arc::DemCellPrediction>& cells) {
  json rows = json::array();
  for (const arc::DemCellPrediction& c : cells)
    rows.push_back({{"B", c.B},
                    {"h", c.h},
                    {"x_out_D", c.x_out},
                    {"x_crit_unvibrated_D", c.x_crit_still},
                    {"x_crit_vibrated_D", c.x_crit_vibrated},
                    {"vibrated_from_D", c.section.x_bottom},
                    {"vibrated_to_D", c.section.x_top},
                    {"flows_unvibrated", c.flows_still},
                    {"flows_vibrated", c.flows_vibrated}});
  std::cout << json{{"dim", g.dim},
                    {"N", g.N},
                    {"alpha_deg", o.alpha_deg},
                    {"phi_deg", m.phi / kDeg},
                    {"phi_w_deg", m.phi_w / kDeg},
                    {"packing", g.packing},
                    {"rho_b", m.rho_b},
                    {"T_Pa", T},
                    {"B_crit_D", o.T ? json(nullptr) : json(o.B_crit)},
                    {"cells", rows}}
                   .dump(2)
            << "\n";
}

// DEM mode in Markdown: the inputs and T, then flow or arch for every B by h, and unvibrated.
void print_dem_table(const PredictOptions& o, const arc::DemHopperGeometry& g,
                     const arc::DemMaterial& m, double T,
                     const std::vector<arc::DemCellPrediction>& cells) {
  std::cout << "Stress-arc prediction for the DEM hopper (" << g.dim << "D, N = " << g.N
            << ", alpha = " << o.alpha_deg << " deg, phi = " << fixed(m.phi / kDeg, 2)
            << " deg, phi_w = " << fixed(m.phi_w / kDeg, 2) << " deg, R_vib = " << g.R_vib
            << " D, A = " << g.A << " D)\n"
            << "T = " << fixed(T, 5) << " Pa"
            << (o.T ? " (given)"
                    : " (calibrated: unvibrated critical outlet = " + fixed(o.B_crit, 2) + " D)")
            << "; flow = the vibrated critical arch lies at or below the orifice\n\n";
  std::cout << "| B \\ h (D) |";
  for (double h : o.h) std::cout << " " << h << " |";
  std::cout << " unvibrated |\n|---|";
  for (std::size_t i = 0; i <= o.h.size(); ++i) std::cout << "---|";
  std::cout << "\n";
  std::size_t k = 0;
  for (double B : o.B) {
    std::cout << "| " << B << " |";
    bool still = false;
    for (std::size_t i = 0; i < o.h.size(); ++i, ++k) {
      still = cells[k].flows_still;
      std::cout << " " << (cells[k].flows_vibrated ? "flow" : "arch") << " |";
    }
    std::cout << " " << (still ? "flow" : "arch") << " |\n";
  }
}

int predict_dem(const PredictOptions& o) {
  const arc::DemHopperGeometry g = dem_geometry(o);
  arc::DemMaterial m;
  friction_angles(o, m.phi, m.phi_w);
  m.D = o.D;
  if (!(o.rho_p > 0.0)) throw InputError("--rho", "must be > 0 kg/m^3");
  m.rho_b = arc::bulk_density(o.rho_p, g.packing, o.dim);
  arc::validate(arc::dem_hopper(g, m, 1.0, o.B_crit, {}).material);
  double T = 0.0;
  if (o.critical_outlet)
    throw InputError("--critical-outlet", "is for wedge mode; with --dem give --B-crit in D");
  if (o.T) {
    T = *o.T;
  } else {
    T = arc::calibrate_dem_T(g, m, o.B_crit);
  }
  for (double B : o.B)
    if (!(B > 0.0)) throw InputError("--B", "every orifice must be > 0 D");
  for (double h : o.h)
    if (!(h >= 0.0)) throw InputError("--h", "every vibrator height must be >= 0 D");

  std::vector<arc::DemCellPrediction> cells;
  for (double B : o.B)
    for (double h : o.h) cells.push_back(arc::predict_cell(g, m, T, B, h));

  if (o.format == Format::json)
    print_dem_json(o, g, m, T, cells);
  else
    print_dem_table(o, g, m, T, cells);
  return 0;
}

}  // namespace

void add_arc_commands(CLI::App& app, Action& action) {
  CLI::App* arc = app.add_subcommand("arc", "Stress-arc continuum model (paper section 2)");
  arc->require_subcommand(1);

  auto* t1 = arc->add_subcommand(
      "table1",
      "Reproduce Table 1: fit rho g H / T to the passive row, print every row beside "
      "the paper's value");
  static Format t1_format = Format::md;
  add_format_option(*t1, t1_format);
  t1->callback([&action] { action = [] { return table1(t1_format); }; });

  auto* prof = arc->add_subcommand(
      "profile", "Write the S(x) curves of Fig 3 as CSV and PNG (fig3_profiles.{csv,png})");
  static std::string prof_out = "results/arc";
  static int prof_points = 400;
  prof->add_option("--out", prof_out, "Output folder")->default_str(prof_out);
  prof->add_option("--points", prof_points, "Points per curve (>= 10)")->default_val(400);
  prof->callback([&action] { action = [] { return profile(prof_out, prof_points); }; });

  auto* pred = arc->add_subcommand(
      "predict",
      "Critical outlet of a wedge with and without vibration; with --dem, which (B, h) cells "
      "of the DEM hopper the model expects to flow");
  static PredictOptions o;
  pred->add_option("--alpha", o.alpha_deg, "Wedge half-angle from the vertical, deg")
      ->default_val(30.0);
  pred->add_option("--phi", o.phi_deg, "Angle of the yield locus, deg (default atan(mu))");
  pred->add_option("--mu", o.mu,
                   "Friction coefficient; phi = atan(mu) (default " + format_number(kDemScene.mu) +
                       ", the DEM's)");
  pred->add_option("--phi-w", o.phi_w_deg, "Wall friction angle, deg (default phi)");
  pred->add_option("--mu-wall", o.mu_wall, "Wall friction coefficient; phi_w = atan(mu_wall)");
  pred->add_option("--T", o.T, "Cohesive stress T = c / tan(phi), Pa");
  pred->add_option("--critical-outlet", o.critical_outlet,
                   "Measured unvibrated critical outlet, m: calibrates T (wedge mode)");
  pred->add_option("--rho-b", o.rho_b, "Bulk density, kg/m^3 (wedge mode)");
  pred->add_option("--H", o.H, "Height of the material surface above the apex, m (wedge mode)");
  pred->add_option("--vib", o.vib, "Vibrated section FROM:TO, m above the apex (repeatable)");
  CLI::Option* dem =
      pred->add_flag("--dem", o.dem, "DEM-hopper mode: lengths in particle diameters D");
  pred->add_option("--input", o.input,
                   "Wedge mode: read the hopper from a JSON file (schemas/arc-hopper.schema.json)")
      ->excludes(dem);
  pred->add_option("--dim", o.dim, "DEM mode: 2 or 3")->capture_default_str();
  pred->add_option("--N", o.N, "DEM mode: particles in the fill")->capture_default_str();
  pred->add_option("--W", o.W, "DEM mode: slab depth in 3D, D")->capture_default_str();
  pred->add_option("--B-crit", o.B_crit,
                   "DEM mode: measured unvibrated critical outlet, D (calibrates T)")
      ->capture_default_str();
  pred->add_option("--B", o.B, "DEM mode: orifices, D")->delimiter(',')->default_str("10,12,14,18");
  pred->add_option("--h", o.h, "DEM mode: vibrator heights, D")
      ->delimiter(',')
      ->default_str("0,3,6,9,12");
  pred->add_option("--R-vib", o.R_vib, "DEM mode: vibrator radius, D")->capture_default_str();
  pred->add_option("--A", o.A, "DEM mode: vibration amplitude, D")->capture_default_str();
  pred->add_option("--D", o.D, "DEM mode: particle diameter unit D, m")->capture_default_str();
  pred->add_option("--rho", o.rho_p, "DEM mode: particle density, kg/m^3")->capture_default_str();
  pred->add_option("--packing", o.packing,
                   "DEM mode: solid fraction of the fill (default " +
                       format_number(settled_packing(2)) + " in 2D, " +
                       format_number(settled_packing(3)) + " in 3D)");
  add_format_option(*pred, o.format, "md|json");
  pred->callback([&action] {
    action = [] {
      if (o.dem) return predict_dem(o);
      if (!o.input.empty()) return predict_wedge(options_from_json(o));
      if (!(o.H > 0.0)) throw InputError("--H", "wedge mode needs the fill height H > 0 m");
      return predict_wedge(o);
    };
  });
}

}  // namespace hopperflow::cli
