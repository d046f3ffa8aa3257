// The early stop of a run whose total discharge has become impossible (docs/statistics.md,
// "Stopping runs that cannot discharge totally"). The bound is empirical: the fastest discharges
// the cell's earlier runs showed, `FastestDischarge`, slowed by nothing and sped up by a margin.
// A run of the cell stops at the first count where even `margin` times that speed could not take
// the discharged fraction to `total` by t_end.
#pragma once

#include <algorithm>
#include <array>
#include <cstddef>
#include <limits>
#include <optional>
#include <vector>

namespace hopperflow::dem {

// shortest[k] (s): the shortest time in which any run added discharged a further
// (k + 1) / kLevels of its particles, from any moment of its curve; infinity if none did.
// Non-decreasing in k by construction. Added curves are (t, fraction) samples in time order.
class FastestDischarge {
 public:
  static constexpr int kLevels = 100;

  FastestDischarge() { shortest_.fill(std::numeric_limits<double>::infinity()); }

  // Folds in a run's curve: any sequence of points with .t (s) and .fraction, in time order.
  template <class Curve>
  void add(const Curve& curve) {
    const std::size_t n = std::size(curve);
    for (int k = 0; k < kLevels; ++k) {
      const double level = (k + 1.0) / kLevels - 1e-12;
      std::size_t j = 0;
      for (std::size_t i = 0; i < n; ++i) {  // j: the first point at least `level` past point i
        j = std::max(j, i);
        while (j < n && curve[j].fraction - curve[i].fraction < level) ++j;
        if (j == n) break;
        shortest_[k] = std::min(shortest_[k], curve[j].t - curve[i].t);
      }
    }
  }

  // The shortest time (s) any added run took to discharge at least `fraction` more, bounded
  // from below by the largest recorded level not above it; none when no level up to it was ever
  // discharged (nothing is known, so nothing is ruled out).
  std::optional<double> shortest_for(double fraction) const {
    for (int k = std::min(kLevels, static_cast<int>(fraction * kLevels + 1e-9)) - 1; k >= 0; --k)
      if (shortest_[k] < std::numeric_limits<double>::infinity()) return shortest_[k];
    return std::nullopt;
  }

  double shortest(int k) const { return shortest_[static_cast<std::size_t>(k)]; }

 private:
  std::array<double, kLevels> shortest_{};
};

struct EarlyStop {
  FastestDischarge fastest;
  double margin = 2.0;  // the run is assumed able to flow this many times faster than seen
  double total = 0.9;   // the fraction of a total discharge (thresholds.total)
};

// True if a run at time t (s) with `fraction` discharged can no longer reach `total` by t_end.
inline bool total_ruled_out(const EarlyStop& e, double fraction, double t, double t_end) {
  const double needed = e.total - fraction;
  if (needed <= 0.0) return false;
  const std::optional<double> shortest = e.fastest.shortest_for(needed);
  return shortest && e.margin * (t_end - t) < *shortest;
}

}  // namespace hopperflow::dem
