#pragma once
// How brightly the colour camera is exposed, read off its pictures. A laser spot is far brighter
// than the room, so its core clips whatever the exposure; what the exposure decides is whether
// the surface under it has room left below the white level to show it. On white paper taken
// just below clipping a spot changes the picture by a few levels, and a detector cannot find
// it. So laserbt's camera runs darker than an auto exposure would: white paper facing the
// room's main light at about kWhitePaperExposure of the white level (perception/README.md,
// "Camera exposure"). The daemon reads every frame's brightness this way now and then and warns
// when the picture is exposed so brightly that its brightest parts clip.

#include <cstdint>
#include <string>

#include "drivers/types.h"

namespace laserbt::perception {

/// Where the camera's exposure should put white paper facing the room's main light: a share of
/// the white level in linear light. The detectors' models are trained on frames taken so (and on
/// frames from 0.5 to 1 for robustness); laserbt render --exposure-target gives such frames.
inline constexpr double kWhitePaperExposure = 0.7;

/// The 8-bit sRGB level of linear light at `share` of the white level (0 below 0, 255 above 1).
int srgbLevel(double share);

/// The end of every message about the exposure: " (the detectors are built for white paper
/// near 218; perception/README.md, \"Camera exposure\")".
std::string exposureAim();

/// What readExposure finds in a picture.
struct ExposureReading {
  /// The level (0..255) that the brightest kBrightShare of the pixels reach, taking each
  /// pixel's largest channel.
  int bright_level = 0;
  /// Share of the pixels at kClipLevel or more in all three channels.
  double clipped_share = 0.0;
  int samples = 0;  ///< pixels read (every second pixel of every second row); 0: no picture

  static constexpr double kBrightShare = 0.02;
  static constexpr int kClipLevel = 250;
};

/// Reads every second pixel of every second row of `image` (BGR). A picture that is not well
/// formed gives samples 0 and levels 0.
ExposureReading readExposure(const drivers::ColorImage& image);

/// Whether a camera's pictures are too bright for the detectors, with some hysteresis so that
/// a picture at the border does not flip the verdict each time.
class ExposureWatch {
 public:
  /// A picture whose bright_level reaches `overexposed_level` is over-exposed; the verdict
  /// returns to "fine" when it falls to `recovered_level` or below.
  explicit ExposureWatch(int overexposed_level = ExposureReading::kClipLevel,
                         int recovered_level = 245);

  enum class Change { kNone, kBecameOverexposed, kRecovered };
  /// Takes a new reading; says whether the verdict changed.
  Change update(const ExposureReading& reading);
  bool overexposed() const { return overexposed_; }

 private:
  int overexposed_level_;
  int recovered_level_;
  bool overexposed_ = false;
};

}  // namespace laserbt::perception
