#include "drivers/sim/world/sim_gripper.h"

#include <gtest/gtest.h>

#include <chrono>
#include <limits>

#include "fake_gantry.h"

namespace laserbt::drivers::sim::world {
namespace {

using std::chrono::milliseconds;
using testing::gantryTool;

Eigen::Isometry3d at(double x, double y, double z) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(x, y, z);
  return X;
}

// A bottle: body r 3.5 cm, 20 cm; cap r 1.6 cm on top (top at 0.225 m).
WorldObject bottle() {
  WorldObject o;
  o.name = "bottle";
  o.X_BaseObject = at(0.3, 0.2, 0.0);
  ObjectPart body, cap;
  body.shape = cap.shape = PartShape::kCylinder;
  body.X_ObjectPart = at(0, 0, 0.1);
  body.dims = {0.035, 0.2, 0};
  cap.X_ObjectPart = at(0, 0, 0.2125);
  cap.dims = {0.016, 0.025, 0};
  o.parts = {body, cap};
  return o;
}

struct Rig {
  ManualClock clock;
  SimObjects objects{{bottle()}, TableSpec{}};
  Eigen::Isometry3d tool = gantryTool(0.3, 0.2, 0.22, 0.0);  // tips 5 mm below the cap top
  SimGripper gripper{clock, SimGripperParams{}, objects, [this] { return tool; }};
  void run(Duration d) {
    const Timestamp end = clock.now() + d;
    while (clock.now() < end) {
      clock.advance(milliseconds(10));
      gripper.step(clock.now());
      objects.followTool(tool);
    }
  }
};

TEST(SimGripper, ClosesOnTheCapAndHoldsIt) {
  Rig r;
  EXPECT_DOUBLE_EQ(r.gripper.state().position, 0.08);
  ASSERT_EQ(r.gripper.close(0.6), CommandStatus::kAccepted);
  r.run(milliseconds(100));
  EXPECT_FALSE(r.gripper.state().holding);  // 0.1 m/s: still closing
  EXPECT_LT(r.gripper.state().position, 0.08);
  r.run(milliseconds(500));
  const GripperState s = r.gripper.state();
  EXPECT_TRUE(s.holding);
  EXPECT_NEAR(s.position, 0.032, 1e-9);
  EXPECT_DOUBLE_EQ(s.effort, 0.6);
  EXPECT_EQ(s.stamp, r.clock.now());
  EXPECT_EQ(r.objects.held(), 0);
}

TEST(SimGripper, ClosesFullyOnNothing) {
  Rig r;
  r.tool = gantryTool(0.6, -0.2, 0.2, 0.0);
  ASSERT_EQ(r.gripper.close(1.0), CommandStatus::kAccepted);
  r.run(milliseconds(1000));
  EXPECT_FALSE(r.gripper.state().holding);
  EXPECT_DOUBLE_EQ(r.gripper.state().position, 0.0);
  EXPECT_EQ(r.objects.held(), -1);
}

TEST(SimGripper, BodyTooWideIsNotGrasped) {
  Rig r;
  r.tool = gantryTool(0.3, 0.2, 0.15, 0.0);  // around the 7 cm body, wider than 6 cm jaws
  SimGripperParams narrow;
  narrow.info.max_opening = 0.06;
  SimGripper g(r.clock, narrow, r.objects, [&r] { return r.tool; });
  ASSERT_EQ(g.close(0.5), CommandStatus::kAccepted);
  for (int i = 0; i < 100; ++i) {
    r.clock.advance(milliseconds(10));
    g.step(r.clock.now());
  }
  EXPECT_FALSE(g.state().holding);
  EXPECT_DOUBLE_EQ(g.state().position, 0.0);
}

TEST(SimGripper, HeldObjectMovesWithTheToolAndDropsWhenOpened) {
  Rig r;
  r.gripper.close(0.5);
  r.run(milliseconds(600));
  ASSERT_TRUE(r.gripper.state().holding);
  r.tool = gantryTool(0.5, 0.0, 0.32, 0.5);  // lift by 10 cm, move, turn
  r.run(milliseconds(10));
  const Eigen::Vector3d p = r.objects.pose(0).translation();
  EXPECT_NEAR(p.x(), 0.5, 1e-9);
  EXPECT_NEAR(p.y(), 0.0, 1e-9);
  EXPECT_NEAR(p.z(), 0.10, 1e-9);
  ASSERT_EQ(r.gripper.open(), CommandStatus::kAccepted);
  EXPECT_FALSE(r.gripper.state().holding);
  EXPECT_EQ(r.objects.held(), -1);
  EXPECT_NEAR(r.objects.pose(0).translation().z(), 0.0, 1e-9);  // back on the table
  r.run(milliseconds(1000));
  EXPECT_DOUBLE_EQ(r.gripper.state().position, 0.08);
  EXPECT_NEAR(r.objects.pose(0).translation().x(), 0.5, 1e-9);  // stays where it was let go
}

TEST(SimGripper, RejectsBadEffortAndCommandsWhileFaulted) {
  Rig r;
  EXPECT_EQ(r.gripper.close(1.5), CommandStatus::kRejectedInvalid);
  EXPECT_EQ(r.gripper.close(std::numeric_limits<double>::quiet_NaN()),
            CommandStatus::kRejectedInvalid);
  r.gripper.injectFault(FaultCode::kOverload, "jaw motor overload");
  EXPECT_EQ(r.gripper.close(0.5), CommandStatus::kRejectedFault);
  EXPECT_EQ(r.gripper.open(), CommandStatus::kRejectedFault);
  EXPECT_EQ(r.gripper.fault().message, "jaw motor overload");
  EXPECT_EQ(r.gripper.clearFault(), CommandStatus::kAccepted);
  EXPECT_EQ(r.gripper.close(0.5), CommandStatus::kAccepted);
}

TEST(SimGripper, ConstructorRejectsBadParameters) {
  ManualClock clock;
  SimObjects objects({}, TableSpec{});
  SimGripperParams p;
  p.speed = -1.0;
  try {
    SimGripper g(clock, p, objects, [] { return Eigen::Isometry3d::Identity(); });
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "SimGripper: speed must be > 0, got -1.000000");
  }
}

}  // namespace
}  // namespace laserbt::drivers::sim::world
