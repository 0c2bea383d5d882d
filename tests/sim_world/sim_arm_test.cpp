#include "drivers/sim/world/sim_arm.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <limits>

namespace laserbt::drivers::sim::world {
namespace {

using std::chrono::milliseconds;

SimArmParams twoJoints() {
  SimArmParams p;
  p.info.name = "two";
  p.info.joint_names = {"a", "b"};
  p.info.min_position = {-1.0, -1.0};
  p.info.max_position = {1.0, 1.0};
  p.info.max_velocity = {0.5, 0.5};
  p.info.max_acceleration = {2.0, 2.0};
  return p;
}

struct Rig {
  ManualClock clock;
  SimArm arm;
  explicit Rig(SimArmParams p = twoJoints()) : arm(clock, std::move(p)) {}
  void run(Duration d, Duration dt = milliseconds(5)) {
    const Timestamp end = clock.now() + d;
    while (clock.now() < end) {
      clock.advance(dt);
      arm.step(clock.now());
    }
  }
  JointState s() { return arm.state(); }
};

TEST(SimArm, VelocityCommandExpiresAndArmStopsByItself) {
  Rig r;
  ASSERT_EQ(r.arm.commandVelocities({{0.4, 0.0}, r.clock.now(), Duration{0}}),
            CommandStatus::kAccepted);
  r.run(milliseconds(90));
  EXPECT_EQ(r.arm.activity(), ArmActivity::kVelocity);
  EXPECT_NEAR(r.s().velocity[0], 0.18, 1e-6);  // 90 ms at 2 rad/s^2
  r.run(milliseconds(20));                     // past the 100 ms watchdog
  EXPECT_EQ(r.arm.activity(), ArmActivity::kStopping);
  r.run(milliseconds(500));
  EXPECT_EQ(r.arm.activity(), ArmActivity::kIdle);
  EXPECT_EQ(r.s().velocity[0], 0.0);
}

TEST(SimArm, ValidForShortensTheCommand) {
  Rig r;
  r.run(milliseconds(50));
  ASSERT_EQ(r.arm.commandVelocities({{0.4, 0.0}, r.clock.now(), milliseconds(30)}),
            CommandStatus::kAccepted);
  r.run(milliseconds(25));
  EXPECT_EQ(r.arm.activity(), ArmActivity::kVelocity);
  r.run(milliseconds(10));
  EXPECT_EQ(r.arm.activity(), ArmActivity::kStopping);
}

TEST(SimArm, AlreadyExpiredCommandIsRejected) {
  Rig r;
  r.run(milliseconds(500));
  EXPECT_EQ(
      r.arm.commandVelocities({{0.4, 0.0}, r.clock.now() - milliseconds(200), milliseconds(50)}),
      CommandStatus::kRejectedExpired);
  EXPECT_EQ(r.arm.activity(), ArmActivity::kIdle);
}

TEST(SimArm, StopDeceleratesWithinMaxAcceleration) {
  Rig r;
  for (int i = 0; i < 40; ++i) {  // keep refreshing the command for 0.4 s
    ASSERT_EQ(r.arm.commandVelocities({{0.5, -0.5}, r.clock.now(), Duration{0}}),
              CommandStatus::kAccepted);
    r.run(milliseconds(10));
  }
  EXPECT_NEAR(r.s().velocity[0], 0.5, 5e-3);
  r.arm.stop();
  EXPECT_EQ(r.arm.activity(), ArmActivity::kStopping);
  double v_prev = r.s().velocity[0];
  const double dt = 0.005;
  int steps = 0;
  while (r.arm.activity() == ArmActivity::kStopping && steps < 1000) {
    r.run(milliseconds(5));
    const double v = r.s().velocity[0];
    EXPECT_LE(std::abs(v - v_prev) / dt, 2.0 + 1e-6) << "step " << steps;
    EXPECT_LE(v, v_prev + 1e-12);
    v_prev = v;
    ++steps;
  }
  EXPECT_EQ(r.arm.activity(), ArmActivity::kIdle);
  // Deceleration from 0.5 rad/s at 2 rad/s^2 takes at least 0.25 s.
  EXPECT_GE(steps * dt, 0.25 - 1e-9);
}

TEST(SimArm, FirstOrderResponseWithTheConfiguredTimeConstant) {
  SimArmParams p = twoJoints();
  p.info.max_acceleration = {1000.0, 1000.0};  // so only the lag shapes the response
  p.time_constant = milliseconds(40);
  Rig r(p);
  ASSERT_EQ(r.arm.commandVelocities({{0.4, 0.0}, r.clock.now(), Duration{0}}),
            CommandStatus::kAccepted);
  r.run(milliseconds(40), milliseconds(1));
  EXPECT_NEAR(r.s().velocity[0], 0.4 * (1.0 - std::exp(-1.0)), 0.01);
}

TEST(SimArm, RejectsInvalidAndOutOfLimitCommands) {
  Rig r;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(r.arm.commandVelocities({{0.1}, Timestamp{0}, Duration{0}}),
            CommandStatus::kRejectedInvalid);
  EXPECT_EQ(r.arm.commandVelocities({{nan, 0.0}, Timestamp{0}, Duration{0}}),
            CommandStatus::kRejectedInvalid);
  EXPECT_EQ(r.arm.commandVelocities({{0.6, 0.0}, Timestamp{0}, Duration{0}}),
            CommandStatus::kRejectedLimits);
  EXPECT_EQ(r.arm.commandVelocities({{0.1, 0.0}, Timestamp{0}, Duration{-1}}),
            CommandStatus::kRejectedInvalid);
  EXPECT_EQ(r.arm.commandPositions({{0.3, 0.1}, Duration{0}}), CommandStatus::kRejectedInvalid);
  EXPECT_EQ(r.arm.commandPositions({{1.3, 0.1}, milliseconds(5000)}),
            CommandStatus::kRejectedLimits);
  EXPECT_EQ(r.arm.commandPositions({{0.3, 0.1}, milliseconds(100)}),
            CommandStatus::kRejectedLimits);  // 3 rad/s > 0.5
  EXPECT_EQ(r.arm.commandTrajectory({}), CommandStatus::kRejectedInvalid);
  EXPECT_EQ(r.arm.activity(), ArmActivity::kIdle);
}

TEST(SimArm, PositionCommandArrivesAndBecomesIdle) {
  Rig r;
  ASSERT_EQ(r.arm.commandPositions({{0.3, -0.2}, milliseconds(1000)}), CommandStatus::kAccepted);
  r.run(milliseconds(500));
  EXPECT_EQ(r.arm.activity(), ArmActivity::kTrajectory);
  EXPECT_NEAR(r.s().position[0], 0.15, 0.01);
  r.run(milliseconds(1000));
  EXPECT_EQ(r.arm.activity(), ArmActivity::kIdle);
  EXPECT_NEAR(r.s().position[0], 0.3, 1e-3);
  EXPECT_NEAR(r.s().position[1], -0.2, 1e-3);
}

TEST(SimArm, TrajectoryIsFollowedThroughItsWaypoints) {
  Rig r;
  JointTrajectory t;
  t.start = Timestamp{0};  // in the past: now
  t.points = {{milliseconds(0), {0.0, 0.0}, {}},
              {milliseconds(1000), {0.3, 0.1}, {}},
              {milliseconds(2000), {0.0, 0.2}, {}}};
  ASSERT_EQ(r.arm.commandTrajectory(t), CommandStatus::kAccepted);
  r.run(milliseconds(1000));
  EXPECT_NEAR(r.s().position[0], 0.3, 0.03);
  r.run(milliseconds(1500));
  EXPECT_EQ(r.arm.activity(), ArmActivity::kIdle);
  EXPECT_NEAR(r.s().position[0], 0.0, 1e-3);
  EXPECT_NEAR(r.s().position[1], 0.2, 1e-3);
}

TEST(SimArm, TrajectoryChecks) {
  Rig r;
  EXPECT_EQ(r.arm.commandTrajectory({Timestamp{0}, {{milliseconds(0), {0.2, 0.0}, {}}}}),
            CommandStatus::kRejectedLimits);  // first waypoint at 0 is not where the arm is
  EXPECT_EQ(r.arm.commandTrajectory(
                {Timestamp{0},
                 {{milliseconds(500), {0.1, 0.0}, {}}, {milliseconds(500), {0.2, 0.0}, {}}}}),
            CommandStatus::kRejectedInvalid);
  EXPECT_EQ(r.arm.commandTrajectory({Timestamp{0}, {{milliseconds(100), {0.2, 0.0}, {}}}}),
            CommandStatus::kRejectedLimits);  // 2 rad/s
  EXPECT_EQ(r.arm.commandTrajectory({Timestamp{0}, {{milliseconds(5000), {1.2, 0.0}, {}}}}),
            CommandStatus::kRejectedLimits);
  EXPECT_EQ(r.arm.commandTrajectory({Timestamp{0}, {{milliseconds(500), {0.1, 0.0}, {1.0, 0.0}}}}),
            CommandStatus::kRejectedLimits);
  EXPECT_EQ(r.arm.activity(), ArmActivity::kIdle);
}

TEST(SimArm, ReachingAJointLimitFaultsUntilCleared) {
  SimArmParams p = twoJoints();
  p.initial_position = {0.9, 0.0};
  Rig r(p);
  for (int i = 0; i < 100 && r.arm.activity() != ArmActivity::kFaulted; ++i) {
    r.arm.commandVelocities({{0.5, 0.0}, r.clock.now(), Duration{0}});
    r.run(milliseconds(10));
  }
  ASSERT_EQ(r.arm.activity(), ArmActivity::kFaulted);
  EXPECT_EQ(r.arm.fault().code, FaultCode::kJointLimit);
  EXPECT_EQ(r.arm.fault().message, "joint 'a' reached its upper limit 1 while moving");
  EXPECT_DOUBLE_EQ(r.s().position[0], 1.0);
  EXPECT_EQ(r.arm.commandVelocities({{-0.1, 0.0}, r.clock.now(), Duration{0}}),
            CommandStatus::kRejectedFault);
  EXPECT_EQ(r.arm.commandPositions({{0.5, 0.0}, milliseconds(2000)}),
            CommandStatus::kRejectedFault);
  r.arm.stop();  // always accepted
  r.run(milliseconds(200));
  EXPECT_EQ(r.arm.clearFault(), CommandStatus::kAccepted);
  EXPECT_EQ(r.arm.activity(), ArmActivity::kIdle);
  EXPECT_EQ(r.arm.commandPositions({{0.5, 0.0}, milliseconds(2000)}), CommandStatus::kAccepted);
}

TEST(SimArm, EmergencyStopBlocksClearFault) {
  Rig r;
  r.arm.setEmergencyStop(true);
  EXPECT_EQ(r.arm.fault().code, FaultCode::kEmergencyStop);
  EXPECT_EQ(r.arm.clearFault(), CommandStatus::kRejectedFault);
  r.arm.setEmergencyStop(false);
  EXPECT_EQ(r.arm.clearFault(), CommandStatus::kAccepted);
  EXPECT_FALSE(r.arm.fault().active());
  r.arm.injectFault(FaultCode::kCollision, "bumped the table");
  EXPECT_EQ(r.arm.activity(), ArmActivity::kFaulted);
  EXPECT_EQ(r.arm.fault().message, "bumped the table");
}

TEST(SimArm, NewCommandReplacesTheOld) {
  Rig r;
  ASSERT_EQ(r.arm.commandPositions({{0.5, 0.0}, milliseconds(2000)}), CommandStatus::kAccepted);
  r.run(milliseconds(500));
  const double v_before = r.s().velocity[0];
  EXPECT_GT(v_before, 0.2);
  ASSERT_EQ(r.arm.commandVelocities({{-0.2, 0.0}, r.clock.now(), Duration{0}}),
            CommandStatus::kAccepted);
  r.run(milliseconds(80));
  EXPECT_EQ(r.arm.activity(), ArmActivity::kVelocity);
  EXPECT_NEAR(r.s().velocity[0], v_before - 0.16, 1e-6);  // decelerating at 2 rad/s^2
}

TEST(SimArm, StateIsStampedOnTheClock) {
  Rig r;
  r.run(milliseconds(30));
  r.clock.advance(milliseconds(7));  // readState catches up by itself
  const JointState s = r.s();
  EXPECT_EQ(s.stamp, r.clock.now());
  EXPECT_EQ(s.names, (std::vector<std::string>{"a", "b"}));
}

TEST(SimArm, ConstructorRejectsBadParameters) {
  ManualClock clock;
  SimArmParams p = twoJoints();
  p.info.max_velocity = {0.5, 0.0};
  try {
    SimArm arm(clock, p);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "SimArm: joint 'b': max_velocity must be > 0, got 0.000000");
  }
  p = twoJoints();
  p.initial_position = {0.0, 2.0};
  try {
    SimArm arm(clock, p);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(),
                 "SimArm: initial position 2.000000 of joint 'b' is outside [-1.000000, "
                 "1.000000]");
  }
  p = twoJoints();
  p.info.min_position = {0.0};
  EXPECT_THROW(SimArm(clock, p), std::invalid_argument);
}

}  // namespace
}  // namespace laserbt::drivers::sim::world
