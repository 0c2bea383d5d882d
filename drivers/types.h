#pragma once
// Data that flows between devices and the rest of laserbt. Plain buffers, no OpenCV types:
// perception wraps them in cv::Mat headers without copying.

#include <Eigen/Geometry>

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "core/clock.h"

namespace laserbt::drivers {

/// Pinhole intrinsics of a colour image (pixels). Depth is aligned to colour, so the same
/// intrinsics deproject depth pixels. No distortion model: aligned D435 streams are rectified.
struct CameraIntrinsics {
  int width = 640;
  int height = 480;
  double fx = 615.0;  ///< focal length x [px]
  double fy = 615.0;  ///< focal length y [px]
  double cx = 320.0;  ///< principal point x [px]
  double cy = 240.0;  ///< principal point y [px]
};

/// 8-bit colour image, BGR interleaved, row-major, stride = 3 * width.
struct ColorImage {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> bgr;
  /// Positive size and exactly 3 * width * height bytes.
  bool wellFormed() const {
    return width > 0 && height > 0 &&
           bgr.size() == 3u * static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  }
};

/// 16-bit depth image in millimetres, row-major; 0 means "no depth" (a hole).
struct DepthImage {
  int width = 0;
  int height = 0;
  std::vector<std::uint16_t> mm;
};

/// One camera frame: colour and depth aligned pixel by pixel.
struct RgbdFrame {
  ColorImage color;
  DepthImage depth;
  CameraIntrinsics intrinsics;
  Timestamp stamp{0};          ///< acquisition time on the clock the camera was given
  std::uint64_t sequence = 0;  ///< frame counter; a repeat of the same number is a frozen camera
};

/// Joint positions [rad or m], velocities [rad/s or m/s] and efforts, in model joint order.
struct JointState {
  Timestamp stamp{0};
  std::vector<std::string> names;
  std::vector<double> position;
  std::vector<double> velocity;
  std::vector<double> effort;
};

/// State of a 1-DOF gripper.
struct GripperState {
  Timestamp stamp{0};
  double position = 0.0;  ///< opening between the jaws [m]
  double effort = 0.0;    ///< normalised grip effort, 0..1
  bool holding = false;   ///< jaws closed on an object
};

}  // namespace laserbt::drivers
