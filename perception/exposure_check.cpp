#include "perception/exposure_check.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

namespace laserbt::perception {

int srgbLevel(double share) {
  if (!(share > 0.0)) return 0;
  if (share >= 1.0) return 255;
  const double v = share <= 0.0031308 ? 12.92 * share : 1.055 * std::pow(share, 1.0 / 2.4) - 0.055;
  return static_cast<int>(std::lround(255.0 * v));
}

std::string exposureAim() {
  return " (the detectors are built for white paper near " +
         std::to_string(srgbLevel(kWhitePaperExposure)) +
         "; perception/README.md, \"Camera exposure\")";
}

ExposureReading readExposure(const drivers::ColorImage& image) {
  ExposureReading r;
  if (!image.wellFormed()) return r;
  std::array<int, 256> histogram{};
  int clipped = 0;
  const std::size_t stride = 3u * static_cast<std::size_t>(image.width);
  for (int y = 0; y < image.height; y += 2) {
    const std::uint8_t* row = image.bgr.data() + static_cast<std::size_t>(y) * stride;
    for (int x = 0; x < image.width; x += 2) {
      const std::uint8_t* p = row + 3 * x;
      const int high = std::max({p[0], p[1], p[2]});
      const int low = std::min({p[0], p[1], p[2]});
      ++histogram[static_cast<std::size_t>(high)];
      if (low >= ExposureReading::kClipLevel) ++clipped;
      ++r.samples;
    }
  }
  // The level that the brightest kBrightShare reach: walk down from 255.
  const double wanted = ExposureReading::kBrightShare * r.samples;
  int seen = 0;
  for (int level = 255; level >= 0; --level) {
    seen += histogram[static_cast<std::size_t>(level)];
    if (seen >= wanted) {
      r.bright_level = level;
      break;
    }
  }
  r.clipped_share = static_cast<double>(clipped) / r.samples;
  return r;
}

ExposureWatch::ExposureWatch(int overexposed_level, int recovered_level)
    : overexposed_level_(overexposed_level), recovered_level_(recovered_level) {
  if (overexposed_level < 1 || overexposed_level > 255 || recovered_level < 0 ||
      recovered_level >= overexposed_level) {
    throw std::invalid_argument("ExposureWatch: levels must satisfy 0 <= recovered (" +
                                std::to_string(recovered_level) + ") < over-exposed (" +
                                std::to_string(overexposed_level) + ") <= 255");
  }
}

ExposureWatch::Change ExposureWatch::update(const ExposureReading& reading) {
  if (reading.samples == 0) return Change::kNone;
  if (!overexposed_ && reading.bright_level >= overexposed_level_) {
    overexposed_ = true;
    return Change::kBecameOverexposed;
  }
  if (overexposed_ && reading.bright_level <= recovered_level_) {
    overexposed_ = false;
    return Change::kRecovered;
  }
  return Change::kNone;
}

}  // namespace laserbt::perception
