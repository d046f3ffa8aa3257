// Scaling of the stress-arc model to the DEM hopper (paper section 3.2, SPEC section 2):
// a wedge of half-angle alpha with an orifice B at z = 0, filled with N particles, and a
// vibrator at height h above the orifice. Lengths here are in particle diameters D.
#pragma once

#include <vector>

#include "arc/stress_arc.hpp"
#include "common/wedge_fill.hpp"

namespace hopperflow::arc {

struct DemHopperGeometry {
  // No defaults of its own: the callers fill every field from a dem::Scene (sweeps/table.cpp,
  // `arc predict --dem`), whose defaults are the only ones.
  double alpha = 0.0;    // wedge half-angle from the vertical, rad
  int dim = 2;           // 2: one layer of spheres; 3: a slab of depth W
  int N = 0;             // particles in the fill
  double d_mean = 0.0;   // mean particle diameter, D
  double W = 0.0;        // slab depth in 3D, D (unused in 2D)
  double packing = 0.0;  // solid fraction of the fill: area fraction (2D), volume (3D)
  double R_vib = 0.0;    // vibrator radius at rest, D
  double A = 0.0;        // vibration amplitude, D
};

// Height of the settled fill above the orifice, D: N particles at the given packing in the
// trapezoid B + 2 z tan(alpha) wide.
double fill_height(const DemHopperGeometry& g, double B);

// Height of the orifice above the wedge apex, D.
double orifice_x(const DemHopperGeometry& g, double B);

// The wall section (in x above the apex, D) the vibrator at height h covers: the chord of its
// largest circle (radius R_vib + A, centre R_vib - A outside the wall) projected on the vertical.
VibratedSection vibrated_section(const DemHopperGeometry& g, double B, double h);

struct DemCellPrediction {
  double B = 0.0, h = 0.0;       // D
  double x_out = 0.0;            // orifice height above the apex, D
  double x_crit_still = 0.0;     // passive critical arch, D above the apex
  double x_crit_vibrated = 0.0;  // with the section at h active, D above the apex
  VibratedSection section;       // D above the apex
  bool flows_still = false;      // x_crit_still <= x_out
  bool flows_vibrated = false;   // x_crit_vibrated <= x_out
};

struct DemMaterial {
  double phi = 0.0;    // rad, atan(mu) by default
  double phi_w = 0.0;  // rad, atan(mu_wall) by default
  double rho_b = 0.0;  // bulk density of the fill, kg/m^3 (scales T only)
  double D = 1e-4;     // particle diameter unit, m
};

// The stress-arc hopper of one DEM cell (lengths converted to m), with cohesion T (Pa).
Hopper dem_hopper(const DemHopperGeometry& g, const DemMaterial& m, double T, double B,
                  const std::vector<VibratedSection>& vibrated_D);

// Solid fraction of a settled fill when none is given: 0.80 (area, 2D), 0.60 (volume, 3D).
inline double default_packing(int dim) {
  return settled_packing(dim);
}

// Bulk density of the fill, kg/m^3: particle density times solid fraction; in 2D one layer of
// spheres of diameter d fills 2/3 of the slab of depth d it occupies.
inline double bulk_density(double rho_particle, double packing, int dim) {
  return rho_particle * packing * (dim == 2 ? 2.0 / 3.0 : 1.0);
}

// T (Pa) that puts the unvibrated critical outlet of the DEM hopper at B_crit (D).
double calibrate_dem_T(const DemHopperGeometry& g, const DemMaterial& m, double B_crit);

DemCellPrediction predict_cell(const DemHopperGeometry& g, const DemMaterial& m, double T, double B,
                               double h);

}  // namespace hopperflow::arc
