#include "arc/dem_mapping.hpp"

#include <cmath>
#include <numbers>
#include <string>

namespace hopperflow::arc {
namespace {

void check(const DemHopperGeometry& g, double B) {
  if (!(g.alpha > 0.0 && g.alpha < std::numbers::pi / 2))
    throw InvalidInput("alpha", "must be in (0, 90) degrees");
  if (g.dim != 2 && g.dim != 3) throw InvalidInput("dim", "must be 2 or 3");
  if (g.N < 1) throw InvalidInput("N", "must be >= 1");
  if (!(g.d_mean > 0.0)) throw InvalidInput("d_mean", "must be > 0 D");
  if (g.dim == 3 && !(g.W > 0.0)) throw InvalidInput("W", "must be > 0 D");
  if (!(g.packing > 0.0 && g.packing < 1.0)) throw InvalidInput("packing", "must be in (0, 1)");
  if (!(g.A >= 0.0 && g.R_vib >= g.A))
    throw InvalidInput("A", "needs 0 <= A <= R_vib (the vibrator centre lies outside the wall)");
  if (!(B > 0.0)) throw InvalidInput("B", "must be > 0 D");
}

}  // namespace

double fill_height(const DemHopperGeometry& g, double B) {
  check(g, B);
  return wedge_fill_height(g.dim, g.N, g.d_mean, g.W, g.packing, B, g.alpha);
}

double orifice_x(const DemHopperGeometry& g, double B) {
  check(g, B);
  return B / (2.0 * std::tan(g.alpha));
}

VibratedSection vibrated_section(const DemHopperGeometry& g, double B, double h) {
  const double x0 = orifice_x(g, B) + h;
  // Chord of the circle of radius R_vib + A whose centre is R_vib - A from the wall line:
  // half-length sqrt((R+A)^2 - (R-A)^2) = 2 sqrt(R A), along the wall.
  const double half = 2.0 * std::sqrt(g.R_vib * g.A) * std::cos(g.alpha);
  return {std::max(0.0, x0 - half), x0 + half};
}

Hopper dem_hopper(const DemHopperGeometry& g, const DemMaterial& m, double T, double B,
                  const std::vector<VibratedSection>& vibrated_D) {
  Hopper h;
  h.wedge.alpha = g.alpha;
  h.wedge.H = (orifice_x(g, B) + fill_height(g, B)) * m.D;
  h.material.phi = m.phi;
  h.material.phi_w = m.phi_w;
  h.material.T = T;
  h.material.rho_b = m.rho_b;
  for (const VibratedSection& s : vibrated_D) {
    const double top = std::min(s.x_top * m.D, h.wedge.H);
    if (top > s.x_bottom * m.D) h.vibrated.push_back({s.x_bottom * m.D, top});
  }
  return h;
}

double calibrate_dem_T(const DemHopperGeometry& g, const DemMaterial& m, double B_crit) {
  const Hopper h = dem_hopper(g, m, 1.0, B_crit, {});
  return calibrate_T(h, orifice_x(g, B_crit) * m.D);
}

DemCellPrediction predict_cell(const DemHopperGeometry& g, const DemMaterial& m, double T, double B,
                               double h) {
  if (!(h >= 0.0)) throw InvalidInput("h", "must be >= 0 D");
  DemCellPrediction p;
  p.B = B;
  p.h = h;
  p.x_out = orifice_x(g, B);
  p.section = vibrated_section(g, B, h);
  const double top = p.x_out + fill_height(g, B);
  if (p.section.x_top > top)
    throw InvalidInput("h", "the vibrator at h = " + std::to_string(h) +
                                " D lies above the fill (" + std::to_string(top - p.x_out) + " D)");
  p.x_crit_still = critical_x(dem_hopper(g, m, T, B, {})) / m.D;
  p.x_crit_vibrated = critical_x(dem_hopper(g, m, T, B, {p.section})) / m.D;
  // The outlet passes the material if S >= 0 there (paper section 2.2); within 1e-9 D of the
  // arch counts as flowing so that the calibration outlet itself flows.
  p.flows_still = p.x_crit_still <= p.x_out + 1e-9;
  p.flows_vibrated = p.x_crit_vibrated <= p.x_out + 1e-9;
  return p;
}

}  // namespace hopperflow::arc
