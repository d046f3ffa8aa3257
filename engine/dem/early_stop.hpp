// The early stop of a run whose total discharge has become impossible (docs/statistics.md,
// "Stopping runs that cannot discharge totally"). The bound is empirical: the fastest discharges
// the cell's earlier runs showed, `FastestDischarge`, read off their sampled curves so that no
// discharge between the samples can have been faster, and sped up by a margin. A run of the cell
// stops at the first count where even `margin` times that speed could not take the discharged
// fraction to `total` by t_end.
#pragma once

#include <algorithm>
#include <array>
#include <cstddef>
#include <limits>
#include <optional>
#include <vector>

namespace hopperflow::dem {

// shortest[k] (s): a lower bound on the shortest time in which any run added discharged a
// further (k + 1) / kLevels of its particles, from any moment of its curve; infinity if none did.
// Non-decreasing in k by construction. Added curves are (t, fraction) samples in time order of a
// fraction that never falls. Between samples the curve is unknown: if the fraction rose by the
// level between samples i and j (and not before j), the discharge itself may have begun just
// before sample i + 1 and ended just after sample j - 1, so the bound is t[j-1] - t[i+1] (0 when
// j = i + 1), not t[j] - t[i].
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
        const double inner = j > i + 1 ? curve[j - 1].t - curve[i + 1].t : 0.0;
        shortest_[k] = std::min(shortest_[k], std::max(inner, 0.0));
      }
    }
  }

  // The least time (s) any added run can have taken to discharge at least `fraction` more, bounded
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
  // > 0 (thresholds.none): the run's none/partial label must be decided too, not only whether it
  // is total (a bisection tells a partial run from one of class none); 0: total or not only.
  double none = 0.0;
};

// True if a run at time t (s) with `fraction` discharged can no longer reach `level` by t_end.
inline bool level_ruled_out(const EarlyStop& e, double level, double fraction, double t,
                            double t_end) {
  const double needed = level - fraction;
  if (needed <= 0.0) return false;
  const std::optional<double> shortest = e.fastest.shortest_for(needed);
  return shortest && e.margin * (t_end - t) < *shortest;
}

// True if a run at time t (s) with `fraction` discharged can no longer reach `total` by t_end.
inline bool total_ruled_out(const EarlyStop& e, double fraction, double t, double t_end) {
  return level_ruled_out(e, e.total, fraction, t, t_end);
}

// True if the class the run will have at t_end is already known: total is ruled out, and (when
// e.none > 0) the run is partial already or can no longer become partial. The run stops there.
inline bool class_decided(const EarlyStop& e, double fraction, double t, double t_end) {
  if (!total_ruled_out(e, fraction, t, t_end)) return false;
  return e.none <= 0.0 || fraction >= e.none || level_ruled_out(e, e.none, fraction, t, t_end);
}

}  // namespace hopperflow::dem
