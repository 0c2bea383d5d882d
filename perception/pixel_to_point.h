#pragma once
// Places a colour pixel in 3D from the aligned depth image, robust to holes and edges.
//
// Method (pixelToPoint):
//  1. The valid depth pixels (non-zero, within [min_depth_m, max_depth_m]) in a
//     (2 * half_window_px + 1)^2 window around the pixel are collected. Fewer than min_valid:
//     "no depth". Holes and zeros at the spot itself are normal (the laser blinds the stereo
//     matcher); the window reaches past them.
//  2. Those within max_deviation_m of the reference depth are the spot's surface. The
//     reference is the median depth of the valid pixels nearest the spot: those in the
//     smallest square around it that holds at least 9 of them. So at an edge between a near
//     and a far surface the result is the surface the spot is on, also when the other one
//     fills most of the window, and never a point in between. (The window median used before
//     flipped between an object and the table behind it from frame to frame when the spot sat
//     near the object's outline: 5 cm jumps that kept restarting the dwell.) When the caller
//     knows the depth of the surface the spot was on a frame ago (`surface_hint_m` > 0) and at
//     least 3 of those nearest pixels lie on it, that surface is kept: a hole at the spot can
//     be wide enough for the nearest pixels to straddle the outline, and the hint settles the
//     tie without holding on to a surface the spot has left.
//  3. A plane is fitted to that surface by least squares and outliers are rejected, a few times:
//     the plane is fitted as inverse depth linear in pixel offsets, 1/z = a du + b dv + c, which
//     is exact for a plane seen through a pinhole; after each fit every valid pixel whose depth
//     is within max(outlier_sigmas * robust sigma, min_outlier_m) of the plane is an inlier
//     (robust sigma = 1.4826 * median absolute residual), so the plane spans the window even on
//     a steeply tilted table, where the depth changes by several mm per pixel.
//  4. The pixel's ray is intersected with the plane: z = 1/c at the exact (sub-pixel) pixel.
//     So the estimate is unbiased on tilted surfaces and when holes leave the valid pixels on
//     one side of the spot, and its noise falls with the number of pixels (D435 depth noise
//     grows with the square of the distance: ~6 mm per pixel at 1.5 m).
//  5. When the fit is ill-conditioned (inliers nearly on a line, too few of them, or the plane
//     lands further outside the inliers' depth range than that range's own width), the median
//     depth of the inliers is used instead.
// Deterministic; no allocation; about 12 us per call at the defaults (15 x 15 window, measured
// on the 2-core CI-class machine), against a 33 ms frame period.

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "drivers/types.h"

namespace laserbt::perception {

/// How the depth under a pixel is estimated.
struct DepthWindowParams {
  /// Window of (2h+1)^2 depth pixels around the spot [px]; clamped to 0..15.
  int half_window_px = 7;
  int min_valid = 6;         ///< fewer valid depth pixels than this: "no depth"
  double min_depth_m = 0.1;  ///< depth below this is invalid [m]
  double max_depth_m = 6.0;  ///< depth above this is invalid [m]
  /// Valid depths further than this from the reference depth (the median of the valid pixels
  /// nearest the spot) are another surface (edges) [m];
  /// when fewer than min_valid remain, the result is "no depth".
  double max_deviation_m = 0.03;
  bool fit_plane = true;   ///< false: the median of the spot's surface, no plane
  int fit_iterations = 3;  ///< rounds of inlier re-selection and refit after the first plane fit
  double outlier_sigmas = 3.0;   ///< plane residual beyond this many robust sigmas: outlier
  double min_outlier_m = 0.003;  ///< floor of that outlier threshold [m]
  int min_fit_pixels = 12;       ///< fewer inliers than this: median instead of a plane
  /// Smallest spread of the inliers' pixel offsets (smaller eigenvalue of their covariance)
  /// for a plane fit [px^2]; below it, e.g. inliers along one row, the median is used.
  double min_spread_px2 = 1.0;
};

enum class PointStatus {
  kOk,
  kNoDepth,     ///< too few valid depth pixels around the spot
  kOutOfImage,  ///< pixel outside the image (or not finite)
  kBadFrame,    ///< depth image not organized like the intrinsics say (size mismatch)
};

/// Which estimate gave the depth of a kOk result.
enum class DepthMethod {
  kNone,    ///< no depth (status not kOk)
  kPlane,   ///< ray intersected with the plane fitted to the window
  kMedian,  ///< median of the spot's surface (plane fit ill-conditioned)
};

struct PointResult {
  PointStatus status = PointStatus::kNoDepth;
  Eigen::Vector3d point_camera{0.0, 0.0, 0.0};  ///< in the camera optical frame [m] (z forward)
  int valid_pixels = 0;                         ///< depth pixels that agreed with the estimate
  DepthMethod method = DepthMethod::kNone;
};

/// Deprojects `pixel` [px, pixel centres at integers] with the depth estimated as described
/// above; `surface_hint_m`: depth [m] of the spot's surface in the previous frame, 0 for none.
/// Never throws; failures are the status.
PointResult pixelToPoint(const drivers::DepthImage& depth, const drivers::CameraIntrinsics& K,
                         const Eigen::Vector2d& pixel, const DepthWindowParams& params = {},
                         double surface_hint_m = 0.0);

/// Same, and transforms the point to the base frame: point_base = X_BaseCamera * point_camera.
/// Returns false (leaving point_base untouched) when the status is not kOk.
bool pixelToBasePoint(const drivers::DepthImage& depth, const drivers::CameraIntrinsics& K,
                      const Eigen::Isometry3d& X_BaseCamera, const Eigen::Vector2d& pixel,
                      Eigen::Vector3d& point_base, const DepthWindowParams& params = {},
                      PointStatus* status = nullptr);

}  // namespace laserbt::perception
