// The height of a fill in a wedge hopper, in the one form the DEM and the stress-arc mapping
// share, and the two solid fractions they use it with.
#pragma once

#include <cmath>
#include <numbers>

namespace hopperflow {

// Solid fraction of a fill (area fraction in 2D, one layer of spheres; volume fraction in 3D).
// Settled: the packed fill the stress-arc model sees (docs/continuum.md). Loose: the cohesive
// fill as it is poured, before it settles; the DEM sizes its walls by it, so that they hold the
// fill while it comes in (docs/dem.md).
inline double settled_packing(int dim) {
  return dim == 2 ? 0.80 : 0.60;
}
inline double loose_packing(int dim) {
  return dim == 2 ? 0.55 : 0.40;
}

// Height z above the orifice of N spheres of mean diameter d at solid fraction `packing`, in a
// wedge of half-angle alpha (rad) and orifice B; 3D: a slab of depth W. The fill's cross-section
// is the trapezoid B z + z^2 tan(alpha). Any consistent length unit.
inline double wedge_fill_height(int dim, int N, double d, double W, double packing, double B,
                                double alpha) {
  const double solid =
      dim == 2 ? N * std::numbers::pi * d * d / 4.0 : N * std::numbers::pi * d * d * d / 6.0 / W;
  const double area = solid / packing;
  const double t = std::tan(alpha);
  return (-B + std::sqrt(B * B + 4.0 * t * area)) / (2.0 * t);
}

}  // namespace hopperflow
