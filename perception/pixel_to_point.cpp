#include "perception/pixel_to_point.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>

namespace laserbt::perception {

namespace {

constexpr int kMaxHalfWindow = 15;
constexpr int kMaxPixels = (2 * kMaxHalfWindow + 1) * (2 * kMaxHalfWindow + 1);

// The valid depth pixels of one window: offsets from the query pixel [px] and depth [mm] (whole
// millimetres, exact in a float).
struct WindowSamples {
  std::array<float, kMaxPixels> du;
  std::array<float, kMaxPixels> dv;
  std::array<float, kMaxPixels> z;
  std::array<float, kMaxPixels> inv_z;  // 1 / depth [1/m]
  std::array<std::uint8_t, kMaxPixels> inlier;
  std::array<std::uint8_t, kMaxPixels> candidate;  // inliers of the next fit, before commit
  std::array<float, kMaxPixels> scratch;
  std::array<std::uint8_t, kMaxPixels> ring;  // Chebyshev distance from the query pixel [px]
  int n = 0;
};

// Median of values[0, n) (n > 0), reordering scratch.
float median(const float* values, int n, std::array<float, kMaxPixels>& scratch) {
  std::copy(values, values + n, scratch.begin());
  std::nth_element(scratch.begin(), scratch.begin() + n / 2, scratch.begin() + n);
  return scratch[static_cast<std::size_t>(n / 2)];
}

// Fewest valid pixels the depth of the spot's own surface is taken from (a 3x3 square).
constexpr int kReferencePixels = 9;
// Of those, how many must lie on the hinted surface for the hint to decide.
constexpr int kHintSupport = 3;

// Depth of the surface the spot is on [mm]: the median of the valid pixels in the smallest
// square around the query pixel that holds at least kReferencePixels of them (min_valid
// when fewer are valid); of those on the hinted surface when enough of them are.
float referenceDepth(WindowSamples& w, int half_window, int min_valid, double hint_mm,
                     double max_deviation_mm) {
  std::array<int, kMaxHalfWindow + 1> per_ring{};
  for (int i = 0; i < w.n; ++i) ++per_ring[w.ring[static_cast<std::size_t>(i)]];
  const int wanted = std::min(w.n, std::max(kReferencePixels, min_valid));
  int radius = 0;
  for (int count = per_ring[0]; count < wanted && radius < half_window;) {
    count += per_ring[static_cast<std::size_t>(++radius)];
  }
  std::array<float, kMaxPixels> near, on_hint;
  int m = 0, h = 0;
  for (int i = 0; i < w.n; ++i) {
    const auto k = static_cast<std::size_t>(i);
    if (w.ring[k] > radius) continue;
    near[static_cast<std::size_t>(m++)] = w.z[k];
    if (hint_mm > 0.0 && std::abs(w.z[k] - hint_mm) <= max_deviation_mm) {
      on_hint[static_cast<std::size_t>(h++)] = w.z[k];
    }
  }
  if (h >= kHintSupport) return median(on_hint.data(), h, w.scratch);
  return median(near.data(), m, w.scratch);
}

// Median depth of the inliers [mm] (at least one inlier).
float inlierMedian(WindowSamples& w) {
  std::array<float, kMaxPixels> tmp;
  int m = 0;
  for (int i = 0; i < w.n; ++i) {
    if (w.inlier[static_cast<std::size_t>(i)]) tmp[static_cast<std::size_t>(m++)] = w.z[i];
  }
  return median(tmp.data(), m, w.scratch);
}

// Least-squares plane 1/z = a du + b dv + c over the inliers. False when ill-conditioned.
bool fitInverseDepthPlane(const WindowSamples& w, const DepthWindowParams& params,
                          Eigen::Vector3d& abc) {
  // Sums for the normal equations, branch-free over the inlier flags.
  double s1 = 0.0, su = 0.0, sv = 0.0, suu = 0.0, suv = 0.0, svv = 0.0;
  double sw = 0.0, suw = 0.0, svw = 0.0;
  for (int i = 0; i < w.n; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const double f = w.inlier[k];
    const double u = w.du[k];
    const double v = w.dv[k];
    const double iw = f * w.inv_z[k];
    s1 += f;
    su += f * u;
    sv += f * v;
    suu += f * u * u;
    suv += f * u * v;
    svv += f * v * v;
    sw += iw;
    suw += iw * u;
    svw += iw * v;
  }
  const int m = static_cast<int>(s1);
  Eigen::Matrix3d A;
  A << suu, suv, su, suv, svv, sv, su, sv, s1;
  const Eigen::Vector3d rhs(suw, svw, sw);
  if (m < std::max(3, params.min_fit_pixels)) return false;
  // Spread of the pixel offsets: the 2x2 covariance's smaller eigenvalue.
  const double mu = A(0, 2) / m;
  const double mv = A(1, 2) / m;
  const double cuu = A(0, 0) / m - mu * mu;
  const double cvv = A(1, 1) / m - mv * mv;
  const double cuv = A(0, 1) / m - mu * mv;
  const double half_trace = 0.5 * (cuu + cvv);
  const double det = cuu * cvv - cuv * cuv;
  const double min_eig = half_trace - std::sqrt(std::max(0.0, half_trace * half_trace - det));
  if (!(min_eig >= params.min_spread_px2)) return false;
  abc = A.ldlt().solve(rhs);
  return abc.allFinite() && abc.z() > 0.0;
}

// Marks as candidates the samples within the outlier threshold of the plane (the threshold from
// the current inliers' residuals); returns their count.
int selectPlaneInliers(WindowSamples& w, const Eigen::Vector3d& abc,
                       const DepthWindowParams& params) {
  std::array<float, kMaxPixels> residual;
  std::array<float, kMaxPixels> abs_in;
  int m = 0;
  for (int i = 0; i < w.n; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const double inv = abc.x() * w.du[k] + abc.y() * w.dv[k] + abc.z();
    residual[k] = inv > 0.0 ? static_cast<float>(w.z[k] - 1000.0 / inv)  // [mm]
                            : std::numeric_limits<float>::infinity();
    if (w.inlier[k]) abs_in[static_cast<std::size_t>(m++)] = std::abs(residual[k]);
  }
  const double sigma = m > 0 ? 1.4826 * median(abs_in.data(), m, w.scratch) : 0.0;
  const double threshold = std::max(params.outlier_sigmas * sigma, params.min_outlier_m * 1000.0);
  int count = 0;
  for (int i = 0; i < w.n; ++i) {
    const auto k = static_cast<std::size_t>(i);
    w.candidate[k] = std::abs(residual[k]) <= threshold ? 1 : 0;
    count += w.candidate[k];
  }
  return count;
}

}  // namespace

PointResult pixelToPoint(const drivers::DepthImage& depth, const drivers::CameraIntrinsics& K,
                         const Eigen::Vector2d& pixel, const DepthWindowParams& params,
                         double surface_hint_m) {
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
  // Fixed-size buffers on the stack: no allocation per call.
  WindowSamples w;
  const double min_mm = params.min_depth_m * 1000.0;
  const double max_mm = params.max_depth_m * 1000.0;
  for (int v = std::max(0, v0 - h); v <= std::min(depth.height - 1, v0 + h); ++v) {
    const std::uint16_t* row = depth.mm.data() + static_cast<std::size_t>(v) * depth.width;
    for (int u = std::max(0, u0 - h); u <= std::min(depth.width - 1, u0 + h); ++u) {
      const std::uint16_t d = row[u];
      if (d == 0 || d < min_mm || d > max_mm) continue;
      const auto k = static_cast<std::size_t>(w.n++);
      w.du[k] = static_cast<float>(u - pixel.x());
      w.dv[k] = static_cast<float>(v - pixel.y());
      w.z[k] = static_cast<float>(d);
      w.inv_z[k] = 1000.0f / static_cast<float>(d);
      w.ring[k] = static_cast<std::uint8_t>(std::max(std::abs(u - u0), std::abs(v - v0)));
    }
  }
  const int min_valid = std::max(1, params.min_valid);
  if (w.n < min_valid) {
    result.valid_pixels = w.n;
    return result;
  }
  // The spot's surface: depths near those of the valid pixels nearest the spot.
  const double max_deviation_mm = params.max_deviation_m * 1000.0;
  const float reference =
      referenceDepth(w, h, min_valid, std::isfinite(surface_hint_m) ? surface_hint_m * 1000.0 : 0.0,
                     max_deviation_mm);
  int inliers = 0;
  for (int i = 0; i < w.n; ++i) {
    const auto k = static_cast<std::size_t>(i);
    w.inlier[k] = std::abs(w.z[k] - reference) <= max_deviation_mm ? 1 : 0;
    inliers += w.inlier[k];
  }
  if (inliers < min_valid) {
    result.valid_pixels = inliers;
    return result;
  }
  double z = 0.0;
  Eigen::Vector3d abc;
  bool plane = params.fit_plane && fitInverseDepthPlane(w, params, abc);
  for (int it = 0; plane && it < params.fit_iterations; ++it) {
    const int count = selectPlaneInliers(w, abc, params);
    if (count < std::max(min_valid, params.min_fit_pixels)) break;  // keep the last fit
    if (std::equal(w.candidate.begin(), w.candidate.begin() + w.n, w.inlier.begin())) break;
    std::copy(w.candidate.begin(), w.candidate.begin() + w.n, w.inlier.begin());
    inliers = count;
    plane = fitInverseDepthPlane(w, params, abc);
  }
  if (plane) {
    // The plane may extrapolate past its pixels (holes at the spot can leave them all on one
    // side) by about their own depth range, not wildly further.
    float lo = std::numeric_limits<float>::infinity();
    float hi = -lo;
    for (int i = 0; i < w.n; ++i) {
      const auto k = static_cast<std::size_t>(i);
      if (!w.inlier[k]) continue;
      lo = std::min(lo, w.z[k]);
      hi = std::max(hi, w.z[k]);
    }
    z = 1.0 / abc.z();
    const double margin_mm = std::max(params.min_outlier_m * 1000.0, double{hi - lo});
    plane = z * 1000.0 >= lo - margin_mm && z * 1000.0 <= hi + margin_mm;
  }
  if (!plane) z = inlierMedian(w) / 1000.0;  // inliers >= min_valid >= 1 here
  result.valid_pixels = inliers;
  result.method = plane ? DepthMethod::kPlane : DepthMethod::kMedian;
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
