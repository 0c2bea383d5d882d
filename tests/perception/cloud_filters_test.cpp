#include "perception/cloud_filters.h"

#include <gtest/gtest.h>

#include <random>

namespace laserbt::perception {
namespace {

TEST(CloudFilters, InsideShapeWithPadding) {
  LinkShape box{LinkShape::Type::kBox, Eigen::Isometry3d::Identity(), {0.2, 0.1, 0.1}};
  box.X_BaseShape.translation() = Eigen::Vector3d(0.3, 0.0, 0.2);
  EXPECT_TRUE(insideShape(box, {0.39, 0.0, 0.2}, 0.0));
  EXPECT_FALSE(insideShape(box, {0.42, 0.0, 0.2}, 0.0));
  EXPECT_TRUE(insideShape(box, {0.42, 0.0, 0.2}, 0.03));
  LinkShape cyl{LinkShape::Type::kCylinder, Eigen::Isometry3d::Identity(), {0.05, 0.4, 0}};
  EXPECT_TRUE(insideShape(cyl, {0.04, 0.0, 0.19}, 0.0));
  EXPECT_FALSE(insideShape(cyl, {0.04, 0.0, 0.21}, 0.0));
  EXPECT_FALSE(insideShape(cyl, {0.06, 0.0, 0.0}, 0.0));
  LinkShape cap{LinkShape::Type::kCapsule, Eigen::Isometry3d::Identity(), {0.05, 0.4, 0}};
  EXPECT_TRUE(insideShape(cap, {0.0, 0.0, 0.24}, 0.0));  // in the end cap
  EXPECT_FALSE(insideShape(cap, {0.04, 0.0, 0.24}, 0.0));
  LinkShape sphere{LinkShape::Type::kSphere, Eigen::Isometry3d::Identity(), {0.1, 0, 0}};
  EXPECT_TRUE(insideShape(sphere, {0.0, 0.1, 0.0}, 0.001));
  EXPECT_FALSE(insideShape(sphere, {0.0, 0.11, 0.0}, 0.001));
}

TEST(CloudFilters, CropsToTheWorkspaceBox) {
  CloudFilterParams p;
  p.crop_min = {0.0, -0.5, 0.01};
  p.crop_max = {0.8, 0.5, 0.5};
  p.voxel_size_m = 0.0;
  CloudFilter filter(p);
  const Points in = {{0.4f, 0.0f, 0.1f},
                     {0.9f, 0.0f, 0.1f},
                     {0.4f, 0.0f, 0.0f},
                     {0.4f, -0.6f, 0.2f},
                     {0.7f, 0.4f, 0.45f}};
  Points out;
  const CloudFilterStats s = filter.filter(in, {}, out);
  EXPECT_EQ(s.input, 5);
  EXPECT_EQ(s.after_crop, 2);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_TRUE(out[0].isApprox(Eigen::Vector3f(0.4f, 0.0f, 0.1f)));
}

TEST(CloudFilters, RemovesTheRobotsOwnBody) {
  CloudFilterParams p;
  p.voxel_size_m = 0.0;
  p.self_padding_m = 0.02;
  CloudFilter filter(p);
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  LinkShape link{LinkShape::Type::kCapsule, Eigen::Isometry3d::Identity(), {0.04, 0.3, 0}};
  link.X_BaseShape.translation() = Eigen::Vector3d(0.3, 0.1, 0.25);
  link.X_BaseShape.linear() =
      Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 1, 0).normalized()).toRotationMatrix();
  Points in;
  int robot_points = 0;
  for (int i = 0; i < 20000; ++i) {
    const Eigen::Vector3f q(0.3f + 0.3f * u(rng), 0.1f + 0.3f * u(rng), 0.25f + 0.2f * u(rng));
    in.push_back(q);
    if (insideShape(link, q.cast<double>(), 0.02)) ++robot_points;
  }
  ASSERT_GT(robot_points, 200);
  Points out;
  const CloudFilterStats s = filter.filter(in, {link}, out);
  EXPECT_EQ(s.after_crop, 20000);
  EXPECT_EQ(s.after_self, 20000 - robot_points);
  for (const auto& q : out) EXPECT_FALSE(insideShape(link, q.cast<double>(), 0.02));
}

TEST(CloudFilters, VoxelGridKeepsOnePointPerLeaf) {
  CloudFilterParams p;
  p.voxel_size_m = 0.02;
  CloudFilter filter(p);
  Points in;
  // 1000 points in a 1 cm cube (one leaf) and 1000 in another far away.
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(0.0f, 0.009f);
  for (int i = 0; i < 1000; ++i) in.push_back({0.401f + u(rng), 0.001f + u(rng), 0.101f + u(rng)});
  for (int i = 0; i < 1000; ++i) in.push_back({0.601f + u(rng), 0.201f + u(rng), 0.201f + u(rng)});
  Points out;
  const CloudFilterStats s = filter.filter(in, {}, out);
  EXPECT_EQ(s.output, 2);
  ASSERT_EQ(out.size(), 2u);
}

TEST(CloudFilters, DepthImageToBasePoints) {
  drivers::CameraIntrinsics K;
  drivers::DepthImage depth{640, 480, std::vector<std::uint16_t>(640 * 480, 1000)};
  depth.mm[0] = 0;  // a hole
  // Camera 1 m above the table looking straight down: optical z = base -z.
  Eigen::Isometry3d X_BaseCamera = Eigen::Isometry3d::Identity();
  X_BaseCamera.translation() = Eigen::Vector3d(0.4, 0.0, 1.0);
  X_BaseCamera.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
  Points pts;
  ASSERT_TRUE(depthToPoints(depth, K, X_BaseCamera, 1, 0.1, 3.0, pts));
  EXPECT_EQ(pts.size(), 640u * 480u - 1u);
  for (const auto& q : pts) ASSERT_NEAR(q.z(), 0.0, 1e-5);
  ASSERT_TRUE(depthToPoints(depth, K, X_BaseCamera, 2, 0.1, 3.0, pts));
  EXPECT_EQ(pts.size(), 320u * 240u - 1u);
  drivers::DepthImage bad = depth;
  bad.mm.resize(10);
  EXPECT_FALSE(depthToPoints(bad, K, X_BaseCamera, 1, 0.1, 3.0, pts));
  EXPECT_TRUE(pts.empty());

  CloudFilterParams p;
  p.crop_min = {-1.0, -1.0, -0.01};  // keep the table top for this check
  CloudFilter filter(p);
  Points out;
  CloudFilterStats stats;
  ASSERT_TRUE(filter.filterDepth(depth, K, X_BaseCamera, {}, out, &stats));
  EXPECT_EQ(stats.input, 320 * 240 - 1);
  // The 1 m x 0.78 m footprint at 2 cm leaves: about 50 x 39 voxels.
  EXPECT_NEAR(stats.output, 50 * 39, 150);
  EXPECT_FALSE(filter.filterDepth(bad, K, X_BaseCamera, {}, out));
}

TEST(CloudFilters, RejectsBadParameters) {
  CloudFilterParams p;
  p.crop_min = {1.0, 0.0, 0.0};
  p.crop_max = {0.5, 1.0, 1.0};
  try {
    CloudFilter f(p);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(),
                 "CloudFilter: crop_min (1.000000, 0.000000, 0.000000) must be below crop_max "
                 "(0.500000, 1.000000, 1.000000)");
  }
  CloudFilterParams q;
  q.pixel_stride = 0;
  EXPECT_THROW(CloudFilter{q}, std::invalid_argument);
}

}  // namespace
}  // namespace laserbt::perception
