#pragma once
// Summary statistics the benchmarks print.

#include <algorithm>
#include <cstddef>
#include <vector>

namespace laserbt::apps {

/// The p-quantile (0..1) of `v`, interpolated linearly between the two nearest ranks; 0 for an
/// empty vector.
inline double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const double idx = p * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(idx);
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (idx - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

/// The arithmetic mean of `v`; 0 for an empty vector.
inline double mean(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x;
  return v.empty() ? 0.0 : s / static_cast<double>(v.size());
}

}  // namespace laserbt::apps
