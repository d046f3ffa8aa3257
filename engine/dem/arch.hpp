// Where a blocked hopper's arch stands and what carries it (results/REPRODUCTION.md, section
// 13): from a hopper's System, the share of the bed's weight each kind of wall holds up, where
// the strongest contacts sit, how far the bed stands off the vibrators, and the height of the
// arch's free lower surface over the orifice.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "common/median.hpp"
#include "dem/hopper.hpp"
#include "dem/system.hpp"
#include "dem/walls.hpp"

namespace hopperflow::dem {

struct ArchState {
  int particles = 0;              // in the hopper (centre above the orifice level), at rest
  double vibrator_support = 0.0;  // upward force of the vibrators on the bed / its weight
  double wall_support = 0.0;      // the same for the wedge walls (and a closed gate)
  // The strongest contacts (every kind, cohesion excluded), `strong` of them: the median height
  // of their contact points above the orifice (m) and how many touch a vibrator.
  int strong = 0;
  double strong_median_height = 0.0;
  int strong_on_vibrators = 0;
  // The gap between each vibrator's surface and the nearest particle's, m, the mean of the two
  // (0 when a particle touches; overlaps count as 0); 0 without vibrators.
  double vibrator_gap = 0.0;
  // The free lower surface: in each bin one D wide across the orifice, left to right, the lowest
  // bottom (centre height - radius, m) of a particle at rest above the bin; NaN where none.
  std::vector<double> profile;
};

// A particle counts as at rest below this speed, m/s (dem::kSettledSpeed's value).
inline constexpr double kArchRestSpeed = 0.02;

// Reads `sys` (unchanged), a hopper of `scene` (with the frequency its vibrators run at) at its
// current time; `strong` contacts are ranked
// (fewer if the bed has fewer).
template <int Dim>
ArchState measure_arch(const System<Dim>& sys, const Scene& scene, int strong = 20) {
  constexpr int up = Space<Dim>::up;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  ArchState a;
  const Particles<Dim>& p = sys.particles();
  const double D = scene.d_max;
  const std::size_t bins = static_cast<std::size_t>(std::max(1.0, std::round(scene.B / D)));
  a.profile.assign(bins, nan);
  std::vector<VibratorBody> bodies;
  std::vector<double> gaps;
  if (scene.vibrators)
    for (const Vibrator& v : vibrators_of(scene)) {
      bodies.emplace_back(v, radius(v, sys.time));
      gaps.push_back(std::numeric_limits<double>::infinity());
    }
  double weight = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double z = p.x[i][up], x = p.x[i][0], r = p.radius[i];
    for (std::size_t k = 0; k < bodies.size(); ++k)
      gaps[k] = std::min(gaps[k], std::max(0.0, bodies[k].distance(Vec2(x, z)).distance - r));
    if (z <= 0.0) continue;
    weight += scene.g / p.inv_mass[i];
    if (!(p.v[i].norm() < kArchRestSpeed)) continue;
    ++a.particles;
    const double u = (x + 0.5 * scene.B) / scene.B * static_cast<double>(bins);
    if (u < 0.0 || u >= static_cast<double>(bins)) continue;
    double& lowest = a.profile[static_cast<std::size_t>(u)];
    if (std::isnan(lowest) || z - r < lowest) lowest = z - r;
  }
  for (double g : gaps) a.vibrator_gap += std::isfinite(g) ? g / gaps.size() : 0.0;
  const auto records = sys.contact_records();
  double on_vibrators = 0.0, on_walls = 0.0;
  for (const auto& c : records) {
    if (c.body == ContactBody::vibrator) on_vibrators += c.force[up];
    if (c.body == ContactBody::segment) on_walls += c.force[up];
  }
  if (weight > 0.0) {
    a.vibrator_support = on_vibrators / weight;
    a.wall_support = on_walls / weight;
  }
  std::vector<std::pair<double, const ContactRecord<Dim>*>> ranked;
  ranked.reserve(records.size());
  for (const auto& c : records)
    if (c.point[up] > 0.0) ranked.emplace_back(c.force.norm(), &c);
  a.strong = std::min(strong, static_cast<int>(ranked.size()));
  std::partial_sort(ranked.begin(), ranked.begin() + a.strong, ranked.end(),
                    [](const auto& l, const auto& r) { return l.first > r.first; });
  std::vector<double> heights;
  for (int k = 0; k < a.strong; ++k) {
    const auto* c = ranked[static_cast<std::size_t>(k)].second;
    heights.push_back(c->point[up]);
    if (c->body == ContactBody::vibrator) ++a.strong_on_vibrators;
  }
  a.strong_median_height = median_of(std::move(heights));
  return a;
}

}  // namespace hopperflow::dem
