#pragma once
// Places a colour pixel in 3D from the aligned depth image, robust to holes and edges.

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "drivers/types.h"

namespace laserbt::perception {

/// How the depth under a pixel is estimated.
struct DepthWindowParams {
  int half_window_px = 3;    ///< window of (2h+1)^2 depth pixels around the spot [px]
  int min_valid = 6;         ///< fewer valid depth pixels than this: "no depth"
  double min_depth_m = 0.1;  ///< depth below this is invalid [m]
  double max_depth_m = 6.0;  ///< depth above this is invalid [m]
  /// Valid depths further than this from the window median are outliers (edges) [m]; when
  /// fewer than min_valid remain, the result is "no depth".
  double max_deviation_m = 0.03;
};

enum class PointStatus {
  kOk,
  kNoDepth,     ///< too few valid depth pixels around the spot
  kOutOfImage,  ///< pixel outside the image (or not finite)
  kBadFrame,    ///< depth image not organized like the intrinsics say (size mismatch)
};

struct PointResult {
  PointStatus status = PointStatus::kNoDepth;
  Eigen::Vector3d point_camera{0.0, 0.0, 0.0};  ///< in the camera optical frame [m] (z forward)
  int valid_pixels = 0;                         ///< depth pixels that agreed with the estimate
};

/// Deprojects `pixel` [px] with the median of the valid depth around it. Never throws.
PointResult pixelToPoint(const drivers::DepthImage& depth, const drivers::CameraIntrinsics& K,
                         const Eigen::Vector2d& pixel, const DepthWindowParams& params = {});

/// Same, and transforms the point to the base frame: point_base = X_BaseCamera * point_camera.
/// Returns false (leaving point_base untouched) when the status is not kOk.
bool pixelToBasePoint(const drivers::DepthImage& depth, const drivers::CameraIntrinsics& K,
                      const Eigen::Isometry3d& X_BaseCamera, const Eigen::Vector2d& pixel,
                      Eigen::Vector3d& point_base, const DepthWindowParams& params = {},
                      PointStatus* status = nullptr);

}  // namespace laserbt::perception
