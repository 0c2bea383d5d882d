#pragma once
// Internal to perception and its tools: the measurements the classical detector scores, for
// tuning and diagnostics. Not part of the stable interface.

#include <Eigen/Core>

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "perception/spot_detector.h"

namespace laserbt::perception {

/// Measured around one seed (all in 8-bit levels or pixels of the full-resolution image).
struct SpotFeatures {
  Eigen::Vector2d pixel{0.0, 0.0};  ///< weighted centroid [px]
  double radius_px = 0.0;           ///< radius of the half-maximum blob [px]
  double area_px = 0.0;             ///< half-maximum blob area [px^2]
  double elongation = 1.0;          ///< sqrt of the ratio of the blob's second moments
  double fill = 0.0;                ///< blob area / area of its moment ellipse
  double contrast = 0.0;            ///< peak spot light above the local background
  double core_white = 0.0;          ///< mean min(G, B) of the core (saturated cores are white)
  double core_red = 0.0;            ///< mean R - min(G, B) of the core (red LEDs are red)
  double saturated = 0.0;           ///< share of blob pixels with all channels >= 240
  double touches_border = 0.0;      ///< share of blob pixels on the window border (large blob)
  double halo_excess = 0.0;         ///< red excess R - max(G, B) of the ring minus background
  double halo_red = 0.0;            ///< red of the ring minus background red
  double halo_white = 0.0;          ///< min(G, B) of the ring minus background
  double background_red = 0.0;      ///< local background red (median of the window border)
  double background_white = 0.0;    ///< local background min(G, B)
  double background_excess = 0.0;   ///< local background R - max(G, B)
  bool chroma_seed = false;         ///< measured on red chroma instead of brightness
  double level_share = 0.5;         ///< share of the contrast the blob was grown at (0.5..0.9)
  double ring_red_saturated = 0.0;  ///< share of ring pixels with R saturated, G or B not
  double length_px = 0.0;           ///< major-axis length sqrt(12 * largest moment) [px]
  double streak_growth = 0.0;       ///< streak blob area / blob area; 0 when not re-grown
  double confidence = 0.0;
};

/// The scaled feature vector the logistic score is computed on (element 0 is the bias 1).
inline std::array<double, kClassicalFeatureCount> featureVector(const SpotFeatures& f) {
  return {1.0,
          f.contrast / 100.0,
          f.core_white / 100.0,
          f.core_red / 100.0,
          f.saturated,
          f.halo_excess / 50.0,
          f.halo_red / 50.0,
          f.halo_white / 50.0,
          std::log(std::max(f.radius_px, 0.3)),
          std::log(std::max(f.elongation, 1.0)),
          f.fill,
          f.background_red / 100.0,
          f.background_white / 100.0,
          f.background_excess / 100.0,
          f.touches_border,
          f.saturated * f.halo_excess / 50.0,
          f.chroma_seed ? 1.0 : 0.0,
          f.chroma_seed ? f.contrast / 100.0 : 0.0,
          f.level_share,
          f.ring_red_saturated,
          f.ring_red_saturated * f.saturated,
          std::log(std::max(f.length_px, 1.0)),
          f.streak_growth};
}

/// Features of the last detect() call of a classical detector (all scored seeds, best first);
/// false when `detector` is not a classical detector.
bool lastClassicalFeatures(const SpotDetector& detector, std::vector<SpotFeatures>& out);

}  // namespace laserbt::perception
