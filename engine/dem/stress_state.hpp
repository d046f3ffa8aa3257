// The stress state read off the contact forces, as a number (paper section 4.1: "where the
// largest contact forces are near horizontal the material is tending to the passive state, and
// where near vertical it is more active"). In horizontal bands of the hopper, the strongest
// contact forces (elastic + friction + damping, cohesion excluded, as the paper's pictures) give
// a force-weighted orientation tensor in the x-z plane; its major principal direction, measured
// from the horizontal, is 0 deg for a passive (arching) state and 90 deg for an active one.
#pragma once

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "dem/system.hpp"

namespace hopperflow::dem {

struct ForceBand {
  double z_lo = 0.0, z_hi = 0.0;  // m above the orifice
  int contacts = 0;               // strong contacts counted
  double angle_deg = 0.0;         // major principal direction from the horizontal, [0, 90]
  double anisotropy = 0.0;        // (l1 - l2) / (l1 + l2) of the orientation tensor, [0, 1]
};

// strong_fraction: the share of each band's contacts, strongest first, that is counted (0.25:
// the strongest quarter).
template <int Dim>
std::vector<ForceBand> force_orientation_bands(const System<Dim>& sys, double band_height,
                                               double z_top, double strong_fraction = 0.25) {
  struct Item {
    double z, fx, fz, mag;
  };
  const auto records = sys.contact_records();
  const int n_bands = std::max(1, static_cast<int>(std::ceil(z_top / band_height)));
  std::vector<std::vector<Item>> bands(static_cast<std::size_t>(n_bands));
  for (const auto& c : records) {
    const double z = c.point[Space<Dim>::up];
    if (z < 0.0 || z >= z_top) continue;
    const double fx = c.force[0], fz = c.force[Space<Dim>::up];
    const double mag = std::hypot(fx, fz);
    const std::size_t b = std::min(bands.size() - 1, static_cast<std::size_t>(z / band_height));
    if (mag > 0.0) bands[b].push_back({z, fx, fz, mag});
  }
  std::vector<ForceBand> out;
  for (int b = 0; b < n_bands; ++b) {
    std::vector<Item>& items = bands[static_cast<std::size_t>(b)];
    ForceBand band;
    band.z_lo = b * band_height;
    band.z_hi = (b + 1) * band_height;
    std::sort(items.begin(), items.end(),
              [](const Item& a, const Item& c) { return a.mag > c.mag; });
    const std::size_t keep = static_cast<std::size_t>(std::ceil(strong_fraction * items.size()));
    double xx = 0.0, zz = 0.0, xz = 0.0, w = 0.0;
    for (std::size_t k = 0; k < keep; ++k) {
      const Item& it = items[k];
      const double nx = it.fx / it.mag, nz = it.fz / it.mag;
      xx += it.mag * nx * nx;
      zz += it.mag * nz * nz;
      xz += it.mag * nx * nz;
      w += it.mag;
    }
    band.contacts = static_cast<int>(keep);
    if (w > 0.0) {
      xx /= w, zz /= w, xz /= w;
      // Major principal direction of [[xx, xz], [xz, zz]]: angle phi with tan(2 phi) = 2xz/(xx-zz).
      const double phi = 0.5 * std::atan2(2.0 * xz, xx - zz);
      band.angle_deg = std::abs(phi) * 180.0 / std::numbers::pi;
      const double mean = 0.5 * (xx + zz), half = std::hypot(0.5 * (xx - zz), xz);
      band.anisotropy = mean > 0.0 ? half / mean : 0.0;
    }
    out.push_back(band);
  }
  return out;
}

}  // namespace hopperflow::dem
