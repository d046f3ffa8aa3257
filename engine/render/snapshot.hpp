// A picture of the hopper like the paper's Figs 5-13: particles in two random colours, the
// walls and vibrators, and the contact-force vectors (elastic + friction + damping, cohesion
// excluded) at one scale for every picture. Plain data in, PNG out; x-z plane, in m.
#pragma once

#include <array>
#include <string>
#include <vector>

namespace hopperflow::render {

struct SnapshotData {
  std::string title;
  std::vector<double> x, z, radius;   // particles, m (3D: projected on x-z, drawn back to front)
  std::vector<unsigned char> colour;  // 0 or 1
  std::vector<std::array<double, 4>> segments;  // walls: x0, z0, x1, z1, m
  std::vector<std::array<double, 3>> circles;   // vibrators: centre x, z and radius, m
  std::vector<std::array<double, 4>> forces;    // contact point x, z and force fx, fz (N)
  double view_x0 = 0, view_x1 = 0, view_z0 = 0, view_z1 = 0;  // visible window, m
};

// Length of a force bar per newton, m/N: one value for every picture, as the paper.
inline constexpr double kForceScale = 4e-4 / 1e-6;  // 4 D of arrow (D = 1e-4 m) per micronewton

void write_snapshot_png(const SnapshotData& data, const std::string& path, int width_px = 800);

}  // namespace hopperflow::render
