#include "perception/pixel_to_point.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

namespace laserbt::perception {
namespace {

drivers::CameraIntrinsics intrinsics() { return drivers::CameraIntrinsics{}; }

// A fronto-parallel plane at `z_mm`.
drivers::DepthImage plane(std::uint16_t z_mm) {
  drivers::DepthImage d;
  d.width = 640;
  d.height = 480;
  d.mm.assign(640 * 480, z_mm);
  return d;
}

// A plane n . P = d [m] in the camera frame, rendered as depth in mm with Gaussian noise of
// sigma_m (seeded), as a D435 sees a table.
drivers::DepthImage tiltedPlane(const Eigen::Vector3d& n, double d, double sigma_m,
                                std::mt19937_64& rng) {
  const auto K = intrinsics();
  drivers::DepthImage img;
  img.width = K.width;
  img.height = K.height;
  img.mm.resize(static_cast<std::size_t>(K.width) * K.height);
  std::normal_distribution<double> noise(0.0, sigma_m);
  for (int v = 0; v < K.height; ++v) {
    for (int u = 0; u < K.width; ++u) {
      const Eigen::Vector3d ray((u - K.cx) / K.fx, (v - K.cy) / K.fy, 1.0);
      const double z = d / n.dot(ray) + (sigma_m > 0.0 ? noise(rng) : 0.0);
      img.mm[static_cast<std::size_t>(v) * K.width + u] =
          static_cast<std::uint16_t>(std::lround(z * 1000.0));
    }
  }
  return img;
}

// Where the pixel's ray meets the plane n . P = d [m].
Eigen::Vector3d rayPlane(const Eigen::Vector2d& px, const Eigen::Vector3d& n, double d) {
  const auto K = intrinsics();
  const Eigen::Vector3d ray((px.x() - K.cx) / K.fx, (px.y() - K.cy) / K.fy, 1.0);
  return ray * (d / n.dot(ray));
}

// The table seen by the pole camera at its far corner: ~1.5 m away at a grazing ~35 degrees,
// where the depth changes by ~4 mm per image row.
const Eigen::Vector3d kTableNormal = Eigen::Vector3d(0.0, -0.82, -0.57).normalized();
constexpr double kTableDistance = -0.9;  // n . P = d for the camera 0.9 m above the table

void stampHole(drivers::DepthImage& d, double cx, double cy, double r) {
  for (int v = 0; v < d.height; ++v) {
    for (int u = 0; u < d.width; ++u) {
      if ((u - cx) * (u - cx) + (v - cy) * (v - cy) <= r * r) d.mm[v * d.width + u] = 0;
    }
  }
}

TEST(PixelToPoint, DeprojectsWithIntrinsics) {
  const auto K = intrinsics();
  const PointResult r = pixelToPoint(plane(1000), K, {320.0 + 61.5, 240.0 - 123.0});
  ASSERT_EQ(r.status, PointStatus::kOk);
  EXPECT_NEAR(r.point_camera.z(), 1.0, 1e-9);
  EXPECT_NEAR(r.point_camera.x(), 0.1, 1e-9);
  EXPECT_NEAR(r.point_camera.y(), -0.2, 1e-9);
  EXPECT_EQ(r.valid_pixels, 225);  // the default 15 x 15 window
  EXPECT_EQ(r.method, DepthMethod::kPlane);
}

TEST(PixelToPoint, IgnoresHolesAroundTheSpot) {
  auto d = plane(800);
  // The spot pixel and most of its window are holes; a few valid pixels remain.
  for (int v = 237; v <= 243; ++v) {
    for (int u = 317; u <= 323; ++u) d.mm[v * 640 + u] = 0;
  }
  for (int u = 317; u <= 323; ++u) d.mm[237 * 640 + u] = 800;  // one valid row of 7
  DepthWindowParams params;
  params.half_window_px = 3;
  const PointResult r = pixelToPoint(d, intrinsics(), {320.0, 240.0}, params);
  ASSERT_EQ(r.status, PointStatus::kOk);
  EXPECT_NEAR(r.point_camera.z(), 0.8, 1e-9);
  EXPECT_EQ(r.valid_pixels, 7);
  // Seven pixels along one row do not pin a plane: the median is used.
  EXPECT_EQ(r.method, DepthMethod::kMedian);
}

TEST(PixelToPoint, ReportsNoDepthWhenTooFewValid) {
  auto d = plane(800);
  for (int v = 237; v <= 243; ++v) {
    for (int u = 317; u <= 323; ++u) d.mm[v * 640 + u] = 0;
  }
  d.mm[240 * 640 + 320] = 800;  // a single valid pixel is not enough
  DepthWindowParams params;
  params.half_window_px = 3;
  const PointResult r = pixelToPoint(d, intrinsics(), {320.0, 240.0}, params);
  EXPECT_EQ(r.status, PointStatus::kNoDepth);
  EXPECT_EQ(r.valid_pixels, 1);
  EXPECT_EQ(r.method, DepthMethod::kNone);
}

TEST(PixelToPoint, TiltedNoisyPlaneGivesTheRayPlaneIntersection) {
  std::mt19937_64 rng(11);
  // Noise as the D435 at 1.5 m (~6 mm per pixel), a sub-pixel query, over several frames.
  double sum_error = 0.0;
  double max_error = 0.0;
  for (int frame = 0; frame < 5; ++frame) {
    const auto d = tiltedPlane(kTableNormal, kTableDistance, 0.006, rng);
    const Eigen::Vector2d px(400.3 + 7.1 * frame, 150.7 + 3.3 * frame);
    const PointResult r = pixelToPoint(d, intrinsics(), px);
    ASSERT_EQ(r.status, PointStatus::kOk);
    EXPECT_EQ(r.method, DepthMethod::kPlane);
    EXPECT_GT(r.point_camera.z(), 1.3);  // the test's geometry: far away
    const double e = (r.point_camera - rayPlane(px, kTableNormal, kTableDistance)).norm();
    sum_error += e;
    max_error = std::max(max_error, e);
  }
  EXPECT_LT(sum_error / 5.0, 0.0012);
  EXPECT_LT(max_error, 0.0025);
}

TEST(PixelToPoint, HoleAtTheSpotOnATiltedPlaneIsNotBiased) {
  std::mt19937_64 rng(5);
  auto d = tiltedPlane(kTableNormal, kTableDistance, 0.0, rng);
  const Eigen::Vector2d px(410.4, 160.6);
  // A hole over the spot, off-centre: the valid pixels left are mostly below it (nearer).
  stampHole(d, px.x(), px.y() - 4.0, 8.0);
  const Eigen::Vector3d truth = rayPlane(px, kTableNormal, kTableDistance);
  const PointResult r = pixelToPoint(d, intrinsics(), px);
  ASSERT_EQ(r.status, PointStatus::kOk);
  EXPECT_EQ(r.method, DepthMethod::kPlane);
  EXPECT_LT((r.point_camera - truth).norm(), 0.0005);
  // The median of the same pixels is pulled towards the near side by millimetres.
  DepthWindowParams median_only;
  median_only.fit_plane = false;
  const PointResult m = pixelToPoint(d, intrinsics(), px, median_only);
  ASSERT_EQ(m.status, PointStatus::kOk);
  EXPECT_EQ(m.method, DepthMethod::kMedian);
  EXPECT_GT((m.point_camera - truth).norm(), 0.003);
}

TEST(PixelToPoint, ValidPixelsOnOneSideOnlyStillGiveThePlane) {
  std::mt19937_64 rng(23);
  auto d = tiltedPlane(kTableNormal, kTableDistance, 0.003, rng);
  const Eigen::Vector2d px(380.2, 170.4);
  // Only the window's bottom four rows (3 to 7 px below the spot) read depth.
  const int v0 = static_cast<int>(std::lround(px.y()));
  for (int v = v0 - 10; v < v0 + 4; ++v) {
    for (int u = 0; u < d.width; ++u) d.mm[v * d.width + u] = 0;
  }
  const PointResult r = pixelToPoint(d, intrinsics(), px);
  ASSERT_EQ(r.status, PointStatus::kOk);
  EXPECT_EQ(r.method, DepthMethod::kPlane);
  EXPECT_EQ(r.valid_pixels, 15 * 4);
  EXPECT_LT((r.point_camera - rayPlane(px, kTableNormal, kTableDistance)).norm(), 0.002);
}

TEST(PixelToPoint, EdgeBetweenTwoDepthsFitsTheSpotsSurfaceOnly) {
  std::mt19937_64 rng(3);
  auto d = tiltedPlane(kTableNormal, kTableDistance, 0.004, rng);
  const Eigen::Vector2d px(300.6, 200.2);
  // An object 0.3 m nearer fills the window's left 6 columns.
  const int edge_u = static_cast<int>(std::lround(px.x())) - 2;
  for (int v = 0; v < d.height; ++v) {
    for (int u = 0; u < edge_u; ++u) d.mm[v * d.width + u] -= 300;
  }
  const PointResult r = pixelToPoint(d, intrinsics(), px);
  ASSERT_EQ(r.status, PointStatus::kOk);
  EXPECT_EQ(r.method, DepthMethod::kPlane);
  EXPECT_LE(r.valid_pixels, 15 * 10);  // the near object's pixels are not inliers
  EXPECT_LT((r.point_camera - rayPlane(px, kTableNormal, kTableDistance)).norm(), 0.002);
}

TEST(PixelToPoint, SpeckleOutliersAreRejected) {
  std::mt19937_64 rng(17);
  auto d = tiltedPlane(kTableNormal, kTableDistance, 0.002, rng);
  const Eigen::Vector2d px(350.2, 180.9);
  // Every 7th pixel of the window reads 25 mm too near (inside max_deviation_m, so only the
  // plane's outlier test can reject it).
  const int u0 = static_cast<int>(std::lround(px.x()));
  const int v0 = static_cast<int>(std::lround(px.y()));
  int k = 0;
  for (int v = v0 - 7; v <= v0 + 7; ++v) {
    for (int u = u0 - 7; u <= u0 + 7; ++u) {
      if (k++ % 7 == 0) d.mm[v * d.width + u] -= 25;
    }
  }
  const PointResult r = pixelToPoint(d, intrinsics(), px);
  ASSERT_EQ(r.status, PointStatus::kOk);
  EXPECT_EQ(r.method, DepthMethod::kPlane);
  EXPECT_LE(r.valid_pixels, 225 - 225 / 7);
  EXPECT_LT((r.point_camera - rayPlane(px, kTableNormal, kTableDistance)).norm(), 0.001);
}

TEST(PixelToPoint, TooFewPixelsForAPlaneUseTheMedian) {
  auto d = plane(900);
  for (auto& v : d.mm) v = 0;
  // Eight valid pixels (>= min_valid 6, < min_fit_pixels 12) scattered around the spot.
  const int offsets[][2] = {{-5, -4}, {3, -6}, {6, 2}, {-2, 5}, {-6, 1}, {4, 6}, {0, -3}, {2, 1}};
  const std::uint16_t values[] = {899, 901, 900, 902, 898, 900, 925, 900};
  for (int i = 0; i < 8; ++i) d.mm[(240 + offsets[i][1]) * 640 + 320 + offsets[i][0]] = values[i];
  const PointResult r = pixelToPoint(d, intrinsics(), {320.0, 240.0});
  ASSERT_EQ(r.status, PointStatus::kOk);
  EXPECT_EQ(r.method, DepthMethod::kMedian);
  EXPECT_EQ(r.valid_pixels, 8);
  EXPECT_NEAR(r.point_camera.z(), 0.900, 1e-9);
}

TEST(PixelToPoint, EdgeGivesTheSpotsSurfaceNotAnAverage) {
  auto d = plane(1000);
  // Left 3 columns of the window are a near object at 0.5 m; the rest is the table at 1 m.
  for (int v = 0; v < 480; ++v) {
    for (int u = 0; u <= 319; ++u) d.mm[v * 640 + u] = 500;
  }
  const PointResult r = pixelToPoint(d, intrinsics(), {321.0, 240.0});
  ASSERT_EQ(r.status, PointStatus::kOk);
  EXPECT_NEAR(r.point_camera.z(), 1.0, 1e-9);
}

// The spot on an object near its outline: the object fills 5 of the window's 15 columns, the
// table behind it the rest, and the stereo matcher left a hole at the spot. The result is the
// object, the surface the spot is on, not the table that fills most of the window.
TEST(PixelToPoint, SpotNearAnOutlineGivesItsOwnSurfaceNotTheMajority) {
  auto d = plane(1000);
  for (int v = 0; v < 480; ++v) {
    for (int u = 0; u <= 322; ++u) d.mm[v * 640 + u] = 600;
  }
  const Eigen::Vector2d px(320.8, 240.3);
  PointResult r = pixelToPoint(d, intrinsics(), px);
  ASSERT_EQ(r.status, PointStatus::kOk);
  EXPECT_NEAR(r.point_camera.z(), 0.6, 1e-6);
  EXPECT_LE(r.valid_pixels, 15 * 9);  // the table's pixels are not inliers
  stampHole(d, px.x(), px.y(), 2.5);
  r = pixelToPoint(d, intrinsics(), px);
  ASSERT_EQ(r.status, PointStatus::kOk);
  EXPECT_NEAR(r.point_camera.z(), 0.6, 1e-6);
  // One pixel beyond the outline, on the table, the table it is.
  auto e = plane(1000);
  for (int v = 0; v < 480; ++v) {
    for (int u = 0; u <= 322; ++u) e.mm[v * 640 + u] = 600;
  }
  r = pixelToPoint(e, intrinsics(), {324.2, 240.0});
  ASSERT_EQ(r.status, PointStatus::kOk);
  EXPECT_NEAR(r.point_camera.z(), 1.0, 1e-6);
}

// A hole at the spot wide enough that the nearest valid pixels straddle the outline: the
// surface the spot was on a frame ago decides, when enough of those pixels lie on it; a hint
// of a surface that is not there (the spot has moved onto the table) changes nothing.
TEST(PixelToPoint, SurfaceHintSettlesAnOutlineTheHoleStraddles) {
  auto d = plane(1000);
  for (int v = 240; v < 480; ++v) {
    for (int u = 0; u < 640; ++u) d.mm[v * 640 + u] = 600;  // the object from row 240 down
  }
  const Eigen::Vector2d px(320.0, 241.0);  // on the object, a row inside its outline
  stampHole(d, px.x(), px.y(), 4.5);
  // The nearest square with 9 valid pixels has more table than object in it.
  EXPECT_NEAR(pixelToPoint(d, intrinsics(), px).point_camera.z(), 1.0, 1e-6);
  EXPECT_NEAR(pixelToPoint(d, intrinsics(), px, {}, 0.6).point_camera.z(), 0.6, 1e-6);
  EXPECT_NEAR(pixelToPoint(d, intrinsics(), px, {}, 0.602).point_camera.z(), 0.6, 1e-6);
  // Nothing near 0.8 m in the window: the hint is ignored.
  EXPECT_NEAR(pixelToPoint(d, intrinsics(), px, {}, 0.8).point_camera.z(), 1.0, 1e-6);
  // Far from the outline the hint of the object cannot pull the table to it.
  EXPECT_NEAR(pixelToPoint(d, intrinsics(), {320.0, 200.0}, {}, 0.6).point_camera.z(), 1.0, 1e-6);
}

TEST(PixelToPoint, OutOfRangePixelIsAValueNotACrash) {
  const auto d = plane(1000);
  EXPECT_EQ(pixelToPoint(d, intrinsics(), {-3.0, 10.0}).status, PointStatus::kOutOfImage);
  EXPECT_EQ(pixelToPoint(d, intrinsics(), {640.0, 10.0}).status, PointStatus::kOutOfImage);
  EXPECT_EQ(pixelToPoint(d, intrinsics(), {10.0, 1e9}).status, PointStatus::kOutOfImage);
  EXPECT_EQ(pixelToPoint(d, intrinsics(), {std::nan(""), 10.0}).status, PointStatus::kOutOfImage);
  // The image corner is valid (fewer window pixels, still enough).
  EXPECT_EQ(pixelToPoint(d, intrinsics(), {0.0, 0.0}).status, PointStatus::kOk);
  EXPECT_EQ(pixelToPoint(d, intrinsics(), {639.4, 479.4}).status, PointStatus::kOk);
}

TEST(PixelToPoint, UnorganizedDepthIsABadFrame) {
  drivers::DepthImage d = plane(1000);
  d.mm.resize(1000);  // a flat list, not 640x480
  EXPECT_EQ(pixelToPoint(d, intrinsics(), {320.0, 240.0}).status, PointStatus::kBadFrame);
  drivers::DepthImage other = plane(1000);
  other.width = 320;  // disagrees with the intrinsics
  EXPECT_EQ(pixelToPoint(other, intrinsics(), {10.0, 10.0}).status, PointStatus::kBadFrame);
  EXPECT_EQ(pixelToPoint(drivers::DepthImage{}, intrinsics(), {1.0, 1.0}).status,
            PointStatus::kBadFrame);
}

TEST(PixelToPoint, RejectsDepthOutsideTheValidRange) {
  auto d = plane(50);  // 5 cm: closer than min_depth_m
  EXPECT_EQ(pixelToPoint(d, intrinsics(), {320.0, 240.0}).status, PointStatus::kNoDepth);
}

TEST(PixelToPoint, TransformsToTheBaseFrame) {
  Eigen::Isometry3d X_BaseCamera = Eigen::Isometry3d::Identity();
  X_BaseCamera.translation() = Eigen::Vector3d(0.4, -0.9, 0.9);
  X_BaseCamera.linear() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()).toRotationMatrix();
  Eigen::Vector3d p{7.0, 7.0, 7.0};
  PointStatus status = PointStatus::kNoDepth;
  ASSERT_TRUE(
      pixelToBasePoint(plane(1000), intrinsics(), X_BaseCamera, {320.0, 240.0}, p, {}, &status));
  EXPECT_EQ(status, PointStatus::kOk);
  // Camera z (forward) maps to base -y after a +90 degree turn about x.
  EXPECT_TRUE(p.isApprox(Eigen::Vector3d(0.4, -1.9, 0.9), 1e-9)) << p.transpose();
  Eigen::Vector3d untouched{7.0, 7.0, 7.0};
  EXPECT_FALSE(pixelToBasePoint(plane(1000), intrinsics(), X_BaseCamera, {-5.0, 0.0}, untouched, {},
                                &status));
  EXPECT_EQ(status, PointStatus::kOutOfImage);
  EXPECT_EQ(untouched, Eigen::Vector3d(7.0, 7.0, 7.0));
}

}  // namespace
}  // namespace laserbt::perception
