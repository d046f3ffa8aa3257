// bench impact: the one error free of chaos, what the integrator makes of a single head-on
// impact (pair and wall) against the analytic spring-dashpot, over time steps and phases.
#include "dem/impact.hpp"

#include <cmath>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>

#include "common/files.hpp"
#include "lab/lab.hpp"
#include "lab/shared.hpp"

namespace hopperflow::bench {
namespace {

using nlohmann::json;

int impact(const BenchOptions& o) {
  prepare_out(o);
  const dem::Scene s = load(o, "paper-2d", {});
  dem::SystemSettings set = dem::system_settings(s);
  set.particle_law.k_na = 0.0;
  const double r = 0.5 * s.d_mean;
  const double m = s.rho * 4.0 / 3.0 * std::numbers::pi * r * r * r;
  constexpr int kPhases = 64;
  std::ostringstream md;
  json raw = json::object();
  md << "## A single impact against the analytic spring-dashpot (mean particles, 0.1 m/s)\n\n"
        "Head-on, no gravity, no cohesion; pair: both particles at 0.1 m/s, wall: one particle at "
        "0.1 m/s on a "
        "flat wall. e is the ratio of separation to approach speed. A step sees the contact begin "
        "at some "
        "fraction of a step, and e depends on it: each row is "
     << kPhases
     << " impacts whose contacts begin at evenly spread fractions, with the mean and the "
        "range.\n\n";
  for (const bool wall : {false, true}) {
    const dem::SpringDashpot exact = dem::spring_dashpot(s.k_n, s.c_n, wall ? m : 0.5 * m);
    md << "### " << (wall ? "Particle-wall" : "Particle-particle")
       << ": analytic e = " << num(exact.restitution, 4) << ", contact time "
       << num(exact.contact_time * 1e6, 2) << " µs\n\n"
       << "| dt (µs) | steps per contact | mean e | error of mean e | range of e | mean contact "
          "time (µs) |\n"
          "|---|---|---|---|---|---|\n";
    for (double key :
         {0.01e-6, 0.25e-6, 0.5e-6, 1e-6, 2e-6, 4e-6, -1e-6}) {  // negative: float contacts
      const double dt = std::abs(key);
      dem::SystemSettings with = set;
      with.economies.single_precision_contacts = key < 0.0;
      if (wall && with.economies.single_precision_contacts) continue;  // walls are always double
      const dem::ImpactSpread im = dem::over_phases(
          [&](double phase) {
            return wall ? dem::wall_impact(with, r, s.rho, 0.1, dt, phase)
                        : dem::pair_impact(with, r, s.rho, 0.1, dt, phase);
          },
          kPhases);
      auto err = [&](double e) {
        return num(100.0 * (e - exact.restitution) / exact.restitution, 1) + " %";
      };
      const std::string label = num(dt * 1e6, 2) + (key < 0.0 ? " float" : "");
      md << "| " << label << " | " << num(exact.contact_time / dt, 1) << " | "
         << num(im.mean.restitution, 4) << " | " << err(im.mean.restitution) << " | "
         << err(im.low.restitution) << " to " << err(im.high.restitution) << " | "
         << num(im.mean.contact_time * 1e6, 2) << " |\n";
      raw[wall ? "wall" : "pair"][label] = {{"mean_restitution", im.mean.restitution},
                                            {"lowest_restitution", im.low.restitution},
                                            {"highest_restitution", im.high.restitution},
                                            {"mean_contact_time", im.mean.contact_time}};
    }
    md << "\n";
  }
  publish(o, "impact.md", md.str());
  if (!o.out.empty()) write_file(out_path(o, "impact.json"), raw.dump(1) + "\n");
  return 0;
}

}  // namespace

int run_impact(const BenchOptions& o) {
  return impact(o);
}

}  // namespace hopperflow::bench
