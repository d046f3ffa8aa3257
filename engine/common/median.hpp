// The median of a list of numbers, for the engine's measures and the sweeps' statistics alike.
#pragma once

#include <algorithm>
#include <vector>

namespace hopperflow {

// The median of the values (the mean of the middle two for an even count; 0 for none).
inline double median_of(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace hopperflow
