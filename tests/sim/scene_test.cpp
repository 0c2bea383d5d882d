#include "drivers/sim/scene.h"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

namespace laserbt::drivers::sim {
namespace {

Eigen::Isometry3d at(double x, double y, double z) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(x, y, z);
  return X;
}

TEST(CastRay, HitsRectangleFromEitherSide) {
  Scene scene;
  scene.add(Primitive::rectangle(at(0, 0, 0), 1.0, 0.5, Material::white()));
  const auto down = castRay(scene, {0.1, 0.2, 1.0}, {0, 0, -2});
  ASSERT_TRUE(down.has_value());
  EXPECT_NEAR(down->distance, 1.0, 1e-12);
  EXPECT_TRUE(down->point.isApprox(Eigen::Vector3d(0.1, 0.2, 0.0)));
  EXPECT_NEAR(down->normal.z(), 1.0, 1e-12);
  const auto up = castRay(scene, {0.1, 0.2, -0.5}, {0, 0, 1});
  ASSERT_TRUE(up.has_value());
  EXPECT_NEAR(up->normal.z(), -1.0, 1e-12);
  // Outside the rectangle's extent (y half size 0.25): no hit.
  EXPECT_FALSE(castRay(scene, {0.1, 0.3, 1.0}, {0, 0, -1}).has_value());
}

TEST(CastRay, HitsBoxFaceWithOutwardNormal) {
  Scene scene;
  scene.add(Primitive::box(at(1, 0, 0), {0.2, 0.4, 0.6}, Material::white()));
  const auto hit = castRay(scene, {0, 0.05, 0.1}, {1, 0, 0});
  ASSERT_TRUE(hit.has_value());
  EXPECT_NEAR(hit->distance, 0.9, 1e-12);
  EXPECT_TRUE(hit->normal.isApprox(Eigen::Vector3d(-1, 0, 0)));
  const auto top = castRay(scene, {1.05, 0.1, 2.0}, {0, 0, -1});
  ASSERT_TRUE(top.has_value());
  EXPECT_NEAR(top->point.z(), 0.3, 1e-12);
  EXPECT_TRUE(top->normal.isApprox(Eigen::Vector3d(0, 0, 1)));
}

TEST(CastRay, HitsSphereCylinderAndCapsule) {
  Scene scene;
  const int sphere = scene.add(Primitive::sphere({0, 0, 0}, 0.5, Material::white()));
  const auto s = castRay(scene, {-2, 0, 0}, {1, 0, 0});
  ASSERT_TRUE(s.has_value());
  EXPECT_EQ(s->primitive, sphere);
  EXPECT_NEAR(s->distance, 1.5, 1e-12);
  EXPECT_TRUE(s->normal.isApprox(Eigen::Vector3d(-1, 0, 0)));

  Scene cyl;
  cyl.add(Primitive::cylinder(at(0, 0, 0), 0.1, 0.4, Material::white()));
  const auto side = castRay(cyl, {1, 0, 0.05}, {-1, 0, 0});
  ASSERT_TRUE(side.has_value());
  EXPECT_NEAR(side->distance, 0.9, 1e-12);
  EXPECT_TRUE(side->normal.isApprox(Eigen::Vector3d(1, 0, 0)));
  const auto cap = castRay(cyl, {0.05, 0, 1}, {0, 0, -1});
  ASSERT_TRUE(cap.has_value());
  EXPECT_NEAR(cap->point.z(), 0.2, 1e-12);
  EXPECT_TRUE(cap->normal.isApprox(Eigen::Vector3d(0, 0, 1)));

  Scene capsule;
  capsule.add(Primitive::capsule(at(0, 0, 0), 0.1, 0.4, Material::white()));
  const auto end = castRay(capsule, {0, 0, 1}, {0, 0, -1});
  ASSERT_TRUE(end.has_value());
  EXPECT_NEAR(end->point.z(), 0.3, 1e-12);  // half length 0.2 + radius 0.1
  const auto wall = castRay(capsule, {1, 0, 0.1}, {-1, 0, 0});
  ASSERT_TRUE(wall.has_value());
  EXPECT_NEAR(wall->point.x(), 0.1, 1e-12);
}

TEST(CastRay, ReturnsNearestOfSeveralAndRespectsMaxDistance) {
  Scene scene;
  scene.add(Primitive::sphere({3, 0, 0}, 0.5, Material::white()));
  const int near = scene.add(Primitive::sphere({1.5, 0, 0}, 0.2, Material::white()));
  const auto hit = castRay(scene, {0, 0, 0}, {1, 0, 0});
  ASSERT_TRUE(hit.has_value());
  EXPECT_EQ(hit->primitive, near);
  EXPECT_FALSE(castRay(scene, {0, 0, 0}, {1, 0, 0}, 1.0).has_value());
}

TEST(CastRay, ZeroDirectionThrowsWithValues) {
  Scene scene;
  try {
    castRay(scene, {0, 0, 0}, {0, 0, 0});
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("direction must be non-zero"), std::string::npos)
        << e.what();
  }
}

TEST(LookAt, OpticalAxisThroughTargetAndImageUpIsWorldUp) {
  const Eigen::Vector3d eye(0.4, -0.9, 0.9);
  const Eigen::Vector3d target(0.45, 0.0, 0.0);
  const Eigen::Isometry3d X = lookAt(eye, target);
  EXPECT_TRUE(X.translation().isApprox(eye));
  const Eigen::Vector3d t_C = X.inverse() * target;
  EXPECT_NEAR(t_C.x(), 0.0, 1e-12);
  EXPECT_NEAR(t_C.y(), 0.0, 1e-12);
  EXPECT_NEAR(t_C.z(), (target - eye).norm(), 1e-12);
  // Camera y points down in the image: its base-frame z component is negative.
  EXPECT_LT(X.linear().col(1).z(), 0.0);
  EXPECT_NEAR(X.linear().col(0).z(), 0.0, 1e-12);  // no roll
  EXPECT_NEAR(X.linear().determinant(), 1.0, 1e-12);
}

TEST(LookAt, StraightDownThrowsWithValues) {
  try {
    lookAt({0, 0, 1}, {0, 0, 0});
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("straight up/down"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace laserbt::drivers::sim
