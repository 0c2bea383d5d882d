// Tests of the shared laser-node test context: its control loop must behave like the daemon's
// (twist controller on fresh commands, the arm stopped when they expire), or the node tests
// built on it prove nothing.

#include "tests/laser/test_robot_context.h"

#include <gtest/gtest.h>

#include <chrono>

#include "motion/reference_scene.h"

namespace laserbt::laser::testing {
namespace {

using namespace std::chrono_literals;

double maxSpeed(TestRobotContext& ctx) { return ctx.jointVelocities().cwiseAbs().maxCoeff(); }

TEST(TestRobotContextTest, StartsInTheReferenceSetUp) {
  TestRobotContext ctx;
  EXPECT_EQ(ctx.clock().now(), Timestamp{0});
  const motion::JointVector home = motion::referenceHomeConfiguration(ctx.robotModel());
  EXPECT_LT((ctx.jointPositions() - home).norm(), 1e-12);
  EXPECT_LT((ctx.toolPose().translation() - Eigen::Vector3d(0.4, 0.0, 0.3)).norm(), 1e-6);
  ASSERT_TRUE(ctx.namedPose("home"));
  EXPECT_EQ(ctx.namedPoseNames(), std::vector<std::string>{"home"});
  EXPECT_FALSE(ctx.namedPose("elsewhere"));
  ASSERT_NE(ctx.keyboardLayout(), nullptr);
  EXPECT_EQ(ctx.keyboardLayout()->buttons.size(), 10u);
  EXPECT_EQ(ctx.makeCollisionWorld()->boxes().size(), motion::referenceSceneBoxes().size());
  EXPECT_NE(ctx.gripper(), nullptr);
  EXPECT_NE(ctx.feedback(), nullptr);
  EXPECT_EQ(ctx.latestObservation().status, perception::SpotStatus::kNoSpot);
  EXPECT_DOUBLE_EQ(ctx.speedScale(), 1.0);
}

TEST(TestRobotContextTest, PublishesSpotsStampedNowWithIncreasingSequence) {
  TestRobotContext ctx;
  ctx.advance(100ms);
  ctx.showSpot({0.5, 0.1, 0.0});
  const auto a = ctx.latestObservation();
  EXPECT_TRUE(a.present);
  EXPECT_EQ(a.status, perception::SpotStatus::kPresent);
  EXPECT_EQ(a.stamp, Timestamp{100ms});
  EXPECT_EQ(a.sequence, 1u);
  EXPECT_TRUE(a.point.isApprox(Eigen::Vector3d(0.5, 0.1, 0.0)));
  ctx.advance(33ms);
  ctx.hideSpot();
  const auto b = ctx.latestObservation();
  EXPECT_FALSE(b.present);
  EXPECT_EQ(b.status, perception::SpotStatus::kNoSpot);
  EXPECT_EQ(b.stamp, Timestamp{133ms});
  EXPECT_EQ(b.sequence, 2u);
}

TEST(TestRobotContextTest, RunsTheTwistControllerWhileTheCommandIsFreshThenStops) {
  TestRobotContext ctx;
  const Eigen::Vector3d p0 = ctx.toolPose().translation();
  motion::TwistCommand jog;
  jog.linear = Eigen::Vector3d(0.0, 0.025, 0.0);
  for (int i = 0; i < 20; ++i) {
    ctx.commandTwist(jog);
    ctx.advance(50ms);
  }
  EXPECT_TRUE(ctx.commandActive());
  EXPECT_GT(maxSpeed(ctx), 1e-3);
  const Eigen::Vector3d moved = ctx.toolPose().translation() - p0;
  EXPECT_NEAR(moved.y(), 0.025, 0.006);
  EXPECT_LT(std::hypot(moved.x(), moved.z()), 0.002);
  // No refresh: the command expires after the watchdog timeout and the arm comes to rest.
  ctx.advance(150ms);
  EXPECT_FALSE(ctx.commandActive());
  ctx.advance(500ms);
  EXPECT_LT(maxSpeed(ctx), 1e-3);
}

TEST(TestRobotContextTest, ScalesTwistsBySpeedScale) {
  double moved[2];
  for (int k = 0; k < 2; ++k) {
    TestRobotContext ctx;
    ctx.setSpeedScale(k == 0 ? 1.0 : 0.5);
    const double y0 = ctx.toolPose().translation().y();
    motion::TwistCommand jog;
    jog.linear = Eigen::Vector3d(0.0, 0.025, 0.0);
    for (int i = 0; i < 20; ++i) {
      ctx.commandTwist(jog);
      ctx.advance(50ms);
    }
    moved[k] = ctx.toolPose().translation().y() - y0;
  }
  EXPECT_NEAR(moved[1] / moved[0], 0.5, 0.05);
}

TEST(TestRobotContextTest, ForwardsJointVelocitiesAndClearsThem) {
  TestRobotContext ctx;
  const motion::JointVector q0 = ctx.jointPositions();
  ctx.commandJointVelocity({0.2, 0, 0, 0, 0, 0});
  ctx.advance(80ms);
  EXPECT_TRUE(ctx.commandActive());
  EXPECT_GT(ctx.jointVelocities()[0], 0.1);
  ctx.clearCommand();
  EXPECT_FALSE(ctx.commandActive());
  EXPECT_EQ(ctx.clearCount(), 1);
  ctx.advance(500ms);
  EXPECT_LT(maxSpeed(ctx), 1e-3);
  EXPECT_GT(ctx.jointPositions()[0] - q0[0], 0.005);
}

TEST(TestRobotContextTest, RecordsReportsAndRefusesBadSpeedScales) {
  TestRobotContext ctx;
  ctx.reportFailure("planning", "Main/PlanAndGo", "no motion");
  ctx.announceTarget(Eigen::Vector3d(0.5, 0, 0.1));
  ctx.announceTarget(std::nullopt);
  ASSERT_EQ(ctx.failures().size(), 1u);
  EXPECT_EQ(ctx.failures()[0].kind, "planning");
  EXPECT_EQ(ctx.failures()[0].node, "Main/PlanAndGo");
  ASSERT_EQ(ctx.announcedTargets().size(), 2u);
  EXPECT_FALSE(ctx.announcedTargets()[1].has_value());
  EXPECT_THROW(ctx.setSpeedScale(0.0), std::invalid_argument);
  try {
    ctx.setSpeedScale(1.5);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("must be in (0, 1], not 1.5"), std::string::npos)
        << e.what();
  }
}

TEST(TestRobotContextTest, CanBeBuiltWithoutGripperOrFeedback) {
  TestRobotContextParams params;
  params.with_gripper = false;
  params.with_feedback = false;
  TestRobotContext ctx(params);
  EXPECT_EQ(ctx.gripper(), nullptr);
  EXPECT_EQ(ctx.feedback(), nullptr);
  EXPECT_THROW(ctx.simGripper(), std::logic_error);
}

}  // namespace
}  // namespace laserbt::laser::testing
