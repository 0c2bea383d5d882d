#pragma once
// The camera interface: an RGB-D camera delivering colour aligned to depth (DESIGN.md).

#include <optional>
#include <string>

#include "core/clock.h"
#include "drivers/types.h"

namespace laserbt::drivers {

/// What a camera says about itself. Constant for the lifetime of the camera.
struct CameraInfo {
  std::string name;             ///< driver-chosen, for logs ("example:pattern", "replay:DIR")
  CameraIntrinsics intrinsics;  ///< of the colour image; depth is aligned to it [px]
  double frame_rate_hz = 30.0;  ///< nominal rate at which new frames arrive [Hz]
  bool has_depth = true;        ///< false: frames carry an empty DepthImage
};

/// An RGB-D camera.
///
/// Contract every implementation honours:
/// - grab() returns the NEWEST frame that arrived since the previous grab(), or std::nullopt
///   when none arrived within `timeout` (measured on the camera's Clock). Older frames that
///   were never grabbed are dropped, as a real camera's queue does.
/// - RgbdFrame::stamp is the acquisition time on the Clock the camera was given, and
///   RgbdFrame::sequence increases by at least one per new frame. A camera never hands out an
///   old frame with a new stamp: a frozen camera returns std::nullopt (or, if it cannot tell,
///   the same sequence number again), so consumers can detect staleness.
/// - The daemon enforces the contract it can check (apps/daemon/README.md, "Faults"): a frame
///   stamped more than 10 ms after its grab, one grabbed more than camera_timeout_s after its
///   stamp, and one whose colour picture is byte for byte the last new frame's are not new
///   frames, and a camera that delivers only such frames faults like a silent one.
/// - Cameras whose time comes from a simulated clock that nobody advances concurrently return
///   at once instead of waiting (waiting could never end).
/// - grab() never throws; a broken device returns std::nullopt. It is called from one thread.
class Camera {
 public:
  virtual ~Camera() = default;
  /// The newest new frame, or std::nullopt when none arrived within `timeout` [ns, >= 0].
  virtual std::optional<RgbdFrame> grab(Duration timeout) = 0;
  virtual CameraInfo info() const = 0;
};

}  // namespace laserbt::drivers
