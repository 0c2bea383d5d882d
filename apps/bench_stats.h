#pragma once
// Summary statistics the benchmarks print, the thread CPU clock they time with, and the
// detection tally the perception benchmarks share.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <ctime>
#include <vector>

#include "core/clock.h"
#include "perception/spot_detector.h"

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

/// Thread CPU time of the calling thread (benchmarks may read system clocks): what a stage
/// costs on one core, unlike wall time on a loaded machine. Only differences are meaningful.
inline Timestamp threadCpuNow() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return std::chrono::seconds(t.tv_sec) + std::chrono::nanoseconds(t.tv_nsec);
}

/// A reported spot farther than this from the label is not the spot [px]: eval-detector's rule,
/// which the benchmarks share.
inline constexpr double kCorrectPx = 8.0;

/// Per-image detection counts of the perception benchmarks: the best candidate is reported when
/// its confidence reaches the daemon's gate (0.55), and is right within kCorrectPx of a visible
/// spot (eval-detector's rule).
struct SpotAccuracy {
  static constexpr double kGate = 0.55;
  int with_spot = 0, correct = 0, without = 0, false_positives = 0;
  /// Adds one image: `candidates` best first, the spot at (x, y) [px] when `visible`.
  void add(const std::vector<perception::SpotCandidate>& candidates, bool visible, double x,
           double y) {
    const bool report = !candidates.empty() && candidates.front().confidence >= kGate;
    if (visible) {
      ++with_spot;
      if (report && std::hypot(candidates.front().pixel.x() - x,
                               candidates.front().pixel.y() - y) <= kCorrectPx) {
        ++correct;
      }
    } else {
      ++without;
      if (report) ++false_positives;
    }
  }
  /// Share of images with a spot where it was reported right; 0 without such images.
  double recall() const { return with_spot ? static_cast<double>(correct) / with_spot : 0.0; }
  /// Share of images without a spot where one was reported; 0 without such images.
  double fpr() const { return without ? static_cast<double>(false_positives) / without : 0.0; }
};

}  // namespace laserbt::apps
