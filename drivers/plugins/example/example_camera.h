#pragma once
// The example plugin's camera: replays a synthetic test pattern at a fixed rate on the Clock it
// is given. Frame n is acquired at start + n / rate_hz (start = construction time); grab()
// never waits (see drivers/camera.h), it returns the newest frame not yet handed out.

#include <cstdint>

#include "drivers/camera.h"
#include "drivers/plugin_params.h"

namespace laserbt::drivers::example {

/// Parameters (plugin keys in brackets).
struct ExampleCameraParams {
  int width = 640;        ///< [width] 1..4096 [px]
  int height = 480;       ///< [height] 1..4096 [px]
  double rate_hz = 30.0;  ///< [rate_hz] > 0 [Hz]
  int depth_mm = 1000;    ///< [depth_mm] depth of the pattern's plane, 1..65000 [mm]
  /// [freeze_after] > 0: after this many frames no new frame ever arrives (a frozen camera,
  /// for tests of staleness handling); 0 = never freezes.
  long freeze_after = 0;
  /// [repeat_after] > 0: from frame repeat_after on, frames keep arriving with new sequence
  /// numbers and stamps but carry the picture of frame repeat_after - 1 (a driver re-sending
  /// its last buffer, for tests of the daemon's repeated-picture check); 0 = never.
  long repeat_after = 0;
  /// [stamp_lead_ms]: frames are stamped this much after their acquisition time on the given
  /// clock, or before it when negative (a driver stamping with a clock of its own, for tests
  /// of the daemon's stamp checks); 0 = on the given clock.
  long stamp_lead_ms = 0;
  /// [max_level] 1..255: the gradient's brightest level (the square is always 255), so that
  /// the pattern reads as a picture exposed as laserbt's camera should be (perception/
  /// exposure_check.h); 255 makes it over-exposed, for tests of the daemon's exposure check.
  int max_level = 200;

  static ExampleCameraParams fromParameters(plugin::Parameters& p);
};

/// Draws pattern frame `sequence` (colour gradient plus a bright square moving one step per
/// frame, the first pixel's bytes the low 24 bits of `sequence`; depth a plane at depth_mm
/// tilted by one millimetre per row) into `frame`.
void drawTestPattern(const ExampleCameraParams& params, std::uint64_t sequence, RgbdFrame& frame);

class ExampleCamera final : public Camera {
 public:
  /// Throws std::invalid_argument naming the offending parameter and value.
  ExampleCamera(const ExampleCameraParams& params, const Clock& clock);
  std::optional<RgbdFrame> grab(Duration timeout) override;
  CameraInfo info() const override { return info_; }

 private:
  const Clock& clock_;
  ExampleCameraParams params_;
  CameraInfo info_;
  Timestamp start_{0};
  Duration period_{0};
  bool any_sent_ = false;
  std::uint64_t last_sent_ = 0;
};

}  // namespace laserbt::drivers::example
