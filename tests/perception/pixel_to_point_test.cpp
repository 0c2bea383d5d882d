#include "perception/pixel_to_point.h"

#include <gtest/gtest.h>

#include <cmath>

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

TEST(PixelToPoint, DeprojectsWithIntrinsics) {
  const auto K = intrinsics();
  const PointResult r = pixelToPoint(plane(1000), K, {320.0 + 61.5, 240.0 - 123.0});
  ASSERT_EQ(r.status, PointStatus::kOk);
  EXPECT_NEAR(r.point_camera.z(), 1.0, 1e-9);
  EXPECT_NEAR(r.point_camera.x(), 0.1, 1e-9);
  EXPECT_NEAR(r.point_camera.y(), -0.2, 1e-9);
  EXPECT_EQ(r.valid_pixels, 49);
}

TEST(PixelToPoint, IgnoresHolesAroundTheSpot) {
  auto d = plane(800);
  // The spot pixel and most of its window are holes; a few valid pixels remain.
  for (int v = 237; v <= 243; ++v) {
    for (int u = 317; u <= 323; ++u) d.mm[v * 640 + u] = 0;
  }
  for (int u = 317; u <= 323; ++u) d.mm[237 * 640 + u] = 800;  // one valid row of 7
  const PointResult r = pixelToPoint(d, intrinsics(), {320.0, 240.0});
  ASSERT_EQ(r.status, PointStatus::kOk);
  EXPECT_NEAR(r.point_camera.z(), 0.8, 1e-9);
  EXPECT_EQ(r.valid_pixels, 7);
}

TEST(PixelToPoint, ReportsNoDepthWhenTooFewValid) {
  auto d = plane(800);
  for (int v = 237; v <= 243; ++v) {
    for (int u = 317; u <= 323; ++u) d.mm[v * 640 + u] = 0;
  }
  d.mm[240 * 640 + 320] = 800;  // a single valid pixel is not enough
  const PointResult r = pixelToPoint(d, intrinsics(), {320.0, 240.0});
  EXPECT_EQ(r.status, PointStatus::kNoDepth);
  EXPECT_EQ(r.valid_pixels, 1);
}

TEST(PixelToPoint, EdgeGivesMajoritySurfaceNotAnAverage) {
  auto d = plane(1000);
  // Left 3 columns of the window are a near object at 0.5 m; the rest is the table at 1 m.
  for (int v = 0; v < 480; ++v) {
    for (int u = 0; u <= 319; ++u) d.mm[v * 640 + u] = 500;
  }
  const PointResult r = pixelToPoint(d, intrinsics(), {321.0, 240.0});
  ASSERT_EQ(r.status, PointStatus::kOk);
  EXPECT_NEAR(r.point_camera.z(), 1.0, 1e-9);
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
