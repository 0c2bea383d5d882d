#include "perception/pixel_to_point.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace laserbt::perception {

namespace {
constexpr int kMaxHalfWindow = 15;
}

PointResult pixelToPoint(const drivers::DepthImage& depth, const drivers::CameraIntrinsics& K,
                         const Eigen::Vector2d& pixel, const DepthWindowParams& params) {
  PointResult result;
  if (depth.width <= 0 || depth.height <= 0 || depth.width != K.width || depth.height != K.height ||
      depth.mm.size() != static_cast<std::size_t>(depth.width) * depth.height || !(K.fx > 0.0) ||
      !(K.fy > 0.0)) {
    result.status = PointStatus::kBadFrame;
    return result;
  }
  if (!std::isfinite(pixel.x()) || !std::isfinite(pixel.y()) || pixel.x() < -0.5 ||
      pixel.y() < -0.5 || pixel.x() >= depth.width - 0.5 || pixel.y() >= depth.height - 0.5) {
    result.status = PointStatus::kOutOfImage;
    return result;
  }
  const int u0 = static_cast<int>(std::lround(pixel.x()));
  const int v0 = static_cast<int>(std::lround(pixel.y()));
  const int h = std::clamp(params.half_window_px, 0, kMaxHalfWindow);
  // Fixed-size buffer: no allocation per call.
  std::array<std::uint16_t, (2 * kMaxHalfWindow + 1) * (2 * kMaxHalfWindow + 1)> values{};
  int n = 0;
  const double min_mm = params.min_depth_m * 1000.0;
  const double max_mm = params.max_depth_m * 1000.0;
  for (int v = std::max(0, v0 - h); v <= std::min(depth.height - 1, v0 + h); ++v) {
    const std::uint16_t* row = depth.mm.data() + static_cast<std::size_t>(v) * depth.width;
    for (int u = std::max(0, u0 - h); u <= std::min(depth.width - 1, u0 + h); ++u) {
      const std::uint16_t d = row[u];
      if (d != 0 && d >= min_mm && d <= max_mm) values[n++] = d;
    }
  }
  if (n < std::max(1, params.min_valid)) {
    result.status = PointStatus::kNoDepth;
    result.valid_pixels = n;
    return result;
  }
  std::nth_element(values.begin(), values.begin() + n / 2, values.begin() + n);
  const double median_mm = values[n / 2];
  // Second pass: average the depths that agree with the median, so an edge between a near and a
  // far surface gives the majority surface, not a point floating in between.
  const double tol_mm = params.max_deviation_m * 1000.0;
  double sum = 0.0;
  int agree = 0;
  for (int i = 0; i < n; ++i) {
    if (std::abs(values[i] - median_mm) <= tol_mm) {
      sum += values[i];
      ++agree;
    }
  }
  result.valid_pixels = agree;
  if (agree < std::max(1, params.min_valid)) {
    result.status = PointStatus::kNoDepth;
    return result;
  }
  const double z = sum / agree / 1000.0;
  result.point_camera = {(pixel.x() - K.cx) * z / K.fx, (pixel.y() - K.cy) * z / K.fy, z};
  result.status = PointStatus::kOk;
  return result;
}

bool pixelToBasePoint(const drivers::DepthImage& depth, const drivers::CameraIntrinsics& K,
                      const Eigen::Isometry3d& X_BaseCamera, const Eigen::Vector2d& pixel,
                      Eigen::Vector3d& point_base, const DepthWindowParams& params,
                      PointStatus* status) {
  const PointResult r = pixelToPoint(depth, K, pixel, params);
  if (status != nullptr) *status = r.status;
  if (r.status != PointStatus::kOk) return false;
  point_base = X_BaseCamera * r.point_camera;
  return true;
}

}  // namespace laserbt::perception
