#include "drivers/sim/world/sim_objects.h"

#include <gtest/gtest.h>

#include <cmath>

#include "fake_gantry.h"

namespace laserbt::drivers::sim::world {
namespace {

using testing::gantryTool;

Eigen::Isometry3d at(double x, double y, double z) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(x, y, z);
  return X;
}

ObjectPart part(PartShape shape, const Eigen::Vector3d& dims) {
  ObjectPart p;
  p.shape = shape;
  p.dims = dims;
  return p;
}

WorldObject object(const std::string& name, const Eigen::Isometry3d& X, ObjectPart p) {
  WorldObject o;
  o.name = name;
  o.X_BaseObject = X;
  o.parts = {p};
  return o;
}

TEST(SimObjects, HalfExtentsOfTheShapes) {
  const Eigen::Isometry3d I = Eigen::Isometry3d::Identity();
  const Eigen::Vector3d x = Eigen::Vector3d::UnitX(), z = Eigen::Vector3d::UnitZ();
  EXPECT_DOUBLE_EQ(partHalfExtent(part(PartShape::kBox, {0.1, 0.2, 0.3}), I, x), 0.05);
  EXPECT_DOUBLE_EQ(partHalfExtent(part(PartShape::kBox, {0.1, 0.2, 0.3}), I, z), 0.15);
  EXPECT_NEAR(partHalfExtent(part(PartShape::kBox, {0.1, 0.1, 0.3}), I,
                             Eigen::Vector3d(1, 1, 0).normalized()),
              0.1 / std::sqrt(2.0), 1e-12);
  EXPECT_DOUBLE_EQ(partHalfExtent(part(PartShape::kSphere, {0.04, 0, 0}), I, x), 0.04);
  EXPECT_DOUBLE_EQ(partHalfExtent(part(PartShape::kCylinder, {0.03, 0.2, 0}), I, x), 0.03);
  EXPECT_DOUBLE_EQ(partHalfExtent(part(PartShape::kCylinder, {0.03, 0.2, 0}), I, z), 0.1);
  EXPECT_DOUBLE_EQ(partHalfExtent(part(PartShape::kCapsule, {0.03, 0.2, 0}), I, z), 0.13);
}

TEST(SimObjects, ContainsRespectsTheMargin) {
  const ObjectPart cyl = part(PartShape::kCylinder, {0.03, 0.1, 0});
  const Eigen::Isometry3d X = at(0.5, 0.0, 0.05);
  EXPECT_TRUE(partContains(cyl, X, {0.52, 0.0, 0.05}, 0.0));
  EXPECT_FALSE(partContains(cyl, X, {0.535, 0.0, 0.05}, 0.0));
  EXPECT_TRUE(partContains(cyl, X, {0.535, 0.0, 0.05}, 0.01));
  EXPECT_FALSE(partContains(cyl, X, {0.5, 0.0, 0.11}, 0.005));
}

TEST(SimObjects, FindsThePartBetweenTheJaws) {
  SimObjects objects({object("ball", at(0.5, 0.0, 0.03), part(PartShape::kSphere, {0.03, 0, 0})),
                      object("far", at(0.2, 0.3, 0.03), part(PartShape::kSphere, {0.03, 0, 0}))},
                     TableSpec{});
  const JawGeometry jaws;
  // Tool tips 1 cm below the ball's top, pointing down: the jaws pass through the ball.
  auto c = objects.between(gantryTool(0.5, 0.0, 0.05, 0.0), 0.08, jaws);
  ASSERT_TRUE(c.has_value());
  EXPECT_EQ(objects.name(c->object), "ball");
  EXPECT_NEAR(c->width, 0.06, 1e-12);
  // Too narrow an opening, or tool above the ball beyond the jaws' reach: nothing.
  EXPECT_FALSE(objects.between(gantryTool(0.5, 0.0, 0.05, 0.0), 0.05, jaws).has_value());
  EXPECT_FALSE(objects.between(gantryTool(0.5, 0.0, 0.20, 0.0), 0.08, jaws).has_value());
  // Beside the ball along the jaw axis but within half the opening: still between.
  EXPECT_TRUE(objects.between(gantryTool(0.5, 0.035, 0.05, 0.0), 0.08, jaws).has_value());
  EXPECT_FALSE(objects.between(gantryTool(0.5, 0.045, 0.05, 0.0), 0.08, jaws).has_value());
  // Beside it across the jaws (tool x): nothing.
  EXPECT_FALSE(objects.between(gantryTool(0.55, 0.0, 0.05, 0.0), 0.08, jaws).has_value());
}

TEST(SimObjects, HeldObjectFollowsTheToolAndDropsOnRelease) {
  TableSpec table;
  table.X_BaseTable = at(0.4, 0.0, 0.0);
  SimObjects objects(
      {object("block", at(0.5, 0.0, 0.025), part(PartShape::kBox, {0.05, 0.05, 0.05}))}, table);
  objects.attach(0, gantryTool(0.5, 0.0, 0.04, 0.0));
  objects.followTool(gantryTool(0.6, 0.1, 0.30, 0.0));
  EXPECT_TRUE(objects.pose(0).translation().isApprox(Eigen::Vector3d(0.6, 0.1, 0.285)));
  objects.release();
  EXPECT_EQ(objects.held(), -1);
  EXPECT_NEAR(objects.pose(0).translation().z(), 0.025, 1e-12);
  // Released beyond the table edge: down to the floor, 0.75 m below the top.
  objects.attach(0, gantryTool(0.6, 0.1, 0.04, 0.0));
  objects.followTool(gantryTool(0.9, 0.1, 0.30, 0.0));
  objects.release();
  EXPECT_NEAR(objects.pose(0).translation().z(), -0.75 + 0.025, 1e-12);
}

TEST(SimObjects, NonGraspableAndHeldObjectsAreSkipped) {
  WorldObject fixed = object("fixed", at(0.5, 0.0, 0.03), part(PartShape::kSphere, {0.03, 0, 0}));
  fixed.graspable = false;
  SimObjects objects({fixed}, TableSpec{});
  EXPECT_FALSE(objects.between(gantryTool(0.5, 0.0, 0.05, 0.0), 0.08, {}).has_value());
  EXPECT_EQ(objects.find("fixed"), 0);
  EXPECT_EQ(objects.find("none"), -1);
  EXPECT_THROW(objects.attach(3, Eigen::Isometry3d::Identity()), std::out_of_range);
}

}  // namespace
}  // namespace laserbt::drivers::sim::world
