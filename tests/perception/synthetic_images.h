#pragma once
// Test helpers: colour images drawn directly (no renderer), for detector unit tests.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>

#include "drivers/types.h"

namespace laserbt::perception::testing {

inline drivers::ColorImage uniformImage(int w, int h, std::uint8_t b, std::uint8_t g,
                                        std::uint8_t r) {
  drivers::ColorImage img;
  img.width = w;
  img.height = h;
  img.bgr.resize(static_cast<std::size_t>(w) * h * 3);
  for (std::size_t i = 0; i < img.bgr.size(); i += 3) {
    img.bgr[i] = b;
    img.bgr[i + 1] = g;
    img.bgr[i + 2] = r;
  }
  return img;
}

/// Adds light (BGR, in 8-bit levels per unit) with a Gaussian profile, saturating at 255.
inline void addGaussian(drivers::ColorImage& img, double cx, double cy, double sigma, double b,
                        double g, double r) {
  const int rad = static_cast<int>(std::ceil(4 * sigma));
  for (int y = std::max(0, static_cast<int>(cy) - rad);
       y <= std::min(img.height - 1, static_cast<int>(cy) + rad); ++y) {
    for (int x = std::max(0, static_cast<int>(cx) - rad);
         x <= std::min(img.width - 1, static_cast<int>(cx) + rad); ++x) {
      const double k = std::exp(-((x - cx) * (x - cx) + (y - cy) * (y - cy)) / (2 * sigma * sigma));
      std::uint8_t* p = &img.bgr[(static_cast<std::size_t>(y) * img.width + x) * 3];
      p[0] = static_cast<std::uint8_t>(std::min(255.0, p[0] + b * k));
      p[1] = static_cast<std::uint8_t>(std::min(255.0, p[1] + g * k));
      p[2] = static_cast<std::uint8_t>(std::min(255.0, p[2] + r * k));
    }
  }
}

/// A laser spot as a camera sees it: a saturated near-white core in a red halo.
inline void drawLaserSpot(drivers::ColorImage& img, double cx, double cy, double scale = 1.0) {
  addGaussian(img, cx, cy, 4.0 * scale, 10, 10, 150);    // halo
  addGaussian(img, cx, cy, 1.3 * scale, 400, 400, 600);  // core
}

/// Adds uniform noise of +-amplitude levels.
inline void addNoise(drivers::ColorImage& img, int amplitude, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> d(-amplitude, amplitude);
  for (auto& v : img.bgr) v = static_cast<std::uint8_t>(std::clamp(v + d(rng), 0, 255));
}

/// A filled axis-aligned rectangle.
inline void fillRect(drivers::ColorImage& img, int x0, int y0, int x1, int y1, std::uint8_t b,
                     std::uint8_t g, std::uint8_t r) {
  for (int y = std::max(0, y0); y <= std::min(img.height - 1, y1); ++y) {
    for (int x = std::max(0, x0); x <= std::min(img.width - 1, x1); ++x) {
      std::uint8_t* p = &img.bgr[(static_cast<std::size_t>(y) * img.width + x) * 3];
      p[0] = b;
      p[1] = g;
      p[2] = r;
    }
  }
}

}  // namespace laserbt::perception::testing
