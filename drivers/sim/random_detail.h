#pragma once
// Private to the simulation libraries (laserbt_sim, laserbt_sim_world): the random draws of the
// renderer and the data sets. They are fixed here, not left to std::uniform_*_distribution,
// whose results differ between standard libraries: a seed must give the same frames everywhere.

#include <cstdint>
#include <random>

namespace laserbt::drivers::sim::detail {

/// Uniform in [0, 1) from the top 53 bits of one draw.
inline double uniform01(std::mt19937_64& rng) {
  return static_cast<double>(rng() >> 11) * 0x1.0p-53;
}

/// Uniform in [lo, hi) from one draw.
inline double uniform(std::mt19937_64& rng, double lo, double hi) {
  return lo + (hi - lo) * uniform01(rng);
}

}  // namespace laserbt::drivers::sim::detail
