// The example plugin's arm, driven through the Arm interface as the daemon drives it, on a
// ManualClock. Covers the velocity-command expiry contract of drivers/arm.h.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <random>

#include "tests/drivers/drivers_test_support.h"

namespace laserbt::drivers {
namespace {

using std::chrono::milliseconds;
constexpr double kEps = 1e-12;

class ExampleArmTest : public ::testing::Test {
 protected:
  // Two joints, |v| <= 1 rad/s, |a| <= 4 rad/s^2, velocity timeout 0.1 s unless overridden.
  std::unique_ptr<Arm> makeArm(ParameterMap extra = {}) {
    ParameterMap params{{"joints", "2"}, {"max_velocity", "1"}, {"max_acceleration", "4"}};
    for (const auto& [k, v] : extra) params[k] = v;
    return testing::examplePlugin().createArm(params, clock_);
  }
  JointVelocityCommand velocity(std::vector<double> v, Duration valid_for = Duration{0}) {
    return {std::move(v), clock_.now(), valid_for};
  }
  void advance(double seconds) { clock_.advance(fromSeconds(seconds)); }

  ManualClock clock_;
};

TEST_F(ExampleArmTest, InfoReportsParameters) {
  const auto arm = makeArm({{"velocity_timeout_s", "0.25"}, {"max_position", "2"}});
  const ArmInfo info = arm->info();
  EXPECT_EQ(info.name, "example:arm");
  EXPECT_EQ(info.joint_names, (std::vector<std::string>{"joint_1", "joint_2"}));
  EXPECT_EQ(info.max_position, (std::vector<double>{2.0, 2.0}));
  EXPECT_EQ(info.min_position, (std::vector<double>{-3.1, -3.1}));
  EXPECT_EQ(info.max_velocity, (std::vector<double>{1.0, 1.0}));
  EXPECT_EQ(info.max_acceleration, (std::vector<double>{4.0, 4.0}));
  EXPECT_EQ(info.velocity_command_timeout, milliseconds(250));
  const JointState s = arm->state();
  EXPECT_EQ(s.names, info.joint_names);
  EXPECT_EQ(s.position, (std::vector<double>{0.0, 0.0}));
  EXPECT_EQ(arm->activity(), ArmActivity::kIdle);
}

TEST_F(ExampleArmTest, InitialPositionParameter) {
  const auto arm = makeArm({{"initial_position", "0.5,-1"}});
  EXPECT_EQ(arm->state().position, (std::vector<double>{0.5, -1.0}));
  EXPECT_THROW(makeArm({{"initial_position", "0.5"}}), std::runtime_error);
}

TEST_F(ExampleArmTest, VelocityCommandExpiresAndArmStopsByItself) {
  const auto arm = makeArm();
  ASSERT_EQ(arm->commandVelocities(velocity({0.4, -0.2})), CommandStatus::kAccepted);
  advance(0.05);
  JointState s = arm->state();
  EXPECT_EQ(arm->activity(), ArmActivity::kVelocity);
  EXPECT_NEAR(s.velocity[0], 0.2, kEps);  // still accelerating at 4 rad/s^2
  EXPECT_NEAR(s.velocity[1], -0.2, kEps);
  advance(0.1);  // t = 0.15: expired at 0.1, decelerating
  s = arm->state();
  EXPECT_EQ(arm->activity(), ArmActivity::kStopping);
  EXPECT_NEAR(s.velocity[0], 0.2, kEps);
  EXPECT_NEAR(s.velocity[1], 0.0, kEps);
  advance(0.15);  // t = 0.3: at rest without any further call
  s = arm->state();
  EXPECT_EQ(arm->activity(), ArmActivity::kIdle);
  EXPECT_EQ(s.velocity, (std::vector<double>{0.0, 0.0}));
  // Joint 1: ramp up 0.1 s + ramp down 0.1 s at 0.4 rad/s peak; joint 2: 0.05 + 0.05 + 0.05 s.
  EXPECT_NEAR(s.position[0], 0.04, kEps);
  EXPECT_NEAR(s.position[1], -0.02, kEps);
  EXPECT_EQ(s.stamp, fromSeconds(0.3));
}

TEST_F(ExampleArmTest, LazyIntegrationMatchesFineStepping) {
  ManualClock fine_clock;
  const auto coarse = makeArm();
  const auto fine = testing::examplePlugin().createArm(
      {{"joints", "2"}, {"max_velocity", "1"}, {"max_acceleration", "4"}}, fine_clock);
  ASSERT_EQ(coarse->commandVelocities(velocity({0.7, -0.3})), CommandStatus::kAccepted);
  ASSERT_EQ(fine->commandVelocities({{0.7, -0.3}, fine_clock.now(), {}}), CommandStatus::kAccepted);
  for (int i = 0; i < 400; ++i) {
    fine_clock.advance(milliseconds(1));
    fine->state();
  }
  advance(0.4);
  const JointState a = coarse->state();
  const JointState b = fine->state();
  EXPECT_NEAR(a.position[0], b.position[0], 1e-12);
  EXPECT_NEAR(a.position[1], b.position[1], 1e-12);
  // Expired at 0.1 s while still accelerating (0.4 rad/s), then 0.1 s of deceleration.
  EXPECT_NEAR(a.position[0], 0.04, 1e-12);
  EXPECT_NEAR(a.position[1], -0.03, 1e-12);
}

TEST_F(ExampleArmTest, ValidForShortensButNeverExtendsTheWindow) {
  const auto arm = makeArm();
  // 30 ms requested: the ramp towards 1 rad/s stops at 0.12 rad/s.
  ASSERT_EQ(arm->commandVelocities(velocity({1.0, 0.0}, milliseconds(30))),
            CommandStatus::kAccepted);
  advance(0.03);
  EXPECT_NEAR(arm->state().velocity[0], 0.12, kEps);
  advance(0.001);
  EXPECT_EQ(arm->activity(), ArmActivity::kStopping);

  // A stamp far in the future, or a long valid_for, is capped at arrival + timeout.
  const auto other = makeArm();
  ASSERT_EQ(other->commandVelocities(
                {{0.2, 0.0}, clock_.now() + std::chrono::seconds(10), std::chrono::seconds(5)}),
            CommandStatus::kAccepted);
  advance(0.0999);
  EXPECT_EQ(other->activity(), ArmActivity::kVelocity);
  advance(0.0002);
  EXPECT_EQ(other->activity(), ArmActivity::kStopping);
}

TEST_F(ExampleArmTest, StaleCommandIsRejectedOrShortened) {
  const auto arm = makeArm();
  advance(1.0);
  EXPECT_EQ(arm->commandVelocities({{0.1, 0.1}, clock_.now() - milliseconds(100), {}}),
            CommandStatus::kRejectedExpired);
  EXPECT_EQ(arm->activity(), ArmActivity::kIdle);
  // Issued 60 ms ago: 40 ms of validity are left.
  ASSERT_EQ(arm->commandVelocities({{0.1, 0.1}, clock_.now() - milliseconds(60), {}}),
            CommandStatus::kAccepted);
  advance(0.039);
  EXPECT_EQ(arm->activity(), ArmActivity::kVelocity);
  advance(0.002);
  EXPECT_EQ(arm->activity(), ArmActivity::kStopping);
}

TEST_F(ExampleArmTest, InvalidVelocityCommandsChangeNothing) {
  const auto arm = makeArm();
  EXPECT_EQ(arm->commandVelocities(velocity({0.1})), CommandStatus::kRejectedInvalid);
  EXPECT_EQ(arm->commandVelocities(velocity({0.1, NAN})), CommandStatus::kRejectedInvalid);
  EXPECT_EQ(arm->commandVelocities(velocity({0.1, 0.0}, milliseconds(-1))),
            CommandStatus::kRejectedInvalid);
  EXPECT_EQ(arm->commandVelocities(velocity({1.5, 0.0})), CommandStatus::kRejectedLimits);
  advance(0.05);
  EXPECT_EQ(arm->activity(), ArmActivity::kIdle);
  EXPECT_EQ(arm->state().position, (std::vector<double>{0.0, 0.0}));
}

TEST_F(ExampleArmTest, StreamOfCommandsKeepsMovingThenStopsWithinTimeoutAndRamp) {
  const auto arm = makeArm();
  for (int i = 0; i < 50; ++i) {  // 1 s of commands at 50 Hz
    ASSERT_EQ(arm->commandVelocities(velocity({0.5, 0.5})), CommandStatus::kAccepted);
    advance(0.02);
    EXPECT_EQ(arm->activity(), ArmActivity::kVelocity) << i;
  }
  EXPECT_NEAR(arm->state().velocity[0], 0.5, kEps);
  // Last command at t = 0.98: expires at 1.08, at rest 0.125 s later.
  advance(0.08 + 0.125 - 1e-6);
  EXPECT_GT(arm->state().velocity[0], 0.0);
  advance(2e-6);
  EXPECT_EQ(arm->activity(), ArmActivity::kIdle);
  EXPECT_EQ(arm->state().velocity[0], 0.0);
}

TEST_F(ExampleArmTest, RandomCommandsRespectLimitsAndExpiry) {
  const auto arm = makeArm({{"max_position", "100"}, {"min_position", "-100"}});
  std::mt19937 rng(12345);
  std::uniform_real_distribution<double> vel(-1.0, 1.0);
  std::uniform_int_distribution<int> gap_ms(0, 300);
  std::uniform_int_distribution<int> valid_ms(0, 200);
  Timestamp last_arrival = clock_.now();
  for (int i = 0; i < 300; ++i) {
    const JointVelocityCommand c{{vel(rng), vel(rng)}, clock_.now(), milliseconds(valid_ms(rng))};
    ASSERT_EQ(arm->commandVelocities(c), CommandStatus::kAccepted);
    last_arrival = clock_.now();
    const int gap = gap_ms(rng);
    for (int t = 0; t < gap; t += 7) {
      advance(0.007);
      const JointState s = arm->state();
      for (double v : s.velocity) ASSERT_LE(std::abs(v), 1.0 + kEps);
      // The watchdog: at rest once the timeout and the deceleration ramp have passed.
      const double since = toSeconds(clock_.now() - last_arrival);
      if (since > 0.1 + 1.0 / 4.0) {
        ASSERT_EQ(s.velocity, (std::vector<double>{0.0, 0.0})) << i << " " << since;
      }
    }
  }
}

TEST_F(ExampleArmTest, StopDeceleratesWithinLimits) {
  const auto arm = makeArm({{"velocity_timeout_s", "1"}});
  ASSERT_EQ(arm->commandVelocities(velocity({0.8, 0.0})), CommandStatus::kAccepted);
  advance(0.3);
  EXPECT_NEAR(arm->state().velocity[0], 0.8, kEps);
  arm->stop();
  EXPECT_EQ(arm->activity(), ArmActivity::kStopping);
  advance(0.1);
  EXPECT_NEAR(arm->state().velocity[0], 0.4, kEps);
  advance(0.1);
  const JointState s = arm->state();
  EXPECT_EQ(arm->activity(), ArmActivity::kIdle);
  EXPECT_NEAR(s.position[0], 0.24, kEps);  // 0.08 up + 0.08 cruise + 0.08 down
  arm->stop();                             // stopping an idle arm is harmless
  EXPECT_EQ(arm->activity(), ArmActivity::kIdle);
}

TEST_F(ExampleArmTest, TrajectoryPassesWaypointsOnTime) {
  const auto arm = makeArm();
  JointTrajectory t;
  t.points = {{std::chrono::seconds(1), {0.5, -0.5}, {}},
              {std::chrono::seconds(2), {0.5, 0.0}, {}}};
  ASSERT_EQ(arm->commandTrajectory(t), CommandStatus::kAccepted);
  advance(0.5);
  JointState s = arm->state();
  EXPECT_EQ(arm->activity(), ArmActivity::kTrajectory);
  EXPECT_NEAR(s.position[0], 0.25, kEps);
  EXPECT_NEAR(s.position[1], -0.25, kEps);
  EXPECT_NEAR(s.velocity[0], 0.5, kEps);
  advance(1.0);
  s = arm->state();
  EXPECT_NEAR(s.position[0], 0.5, kEps);
  EXPECT_NEAR(s.position[1], -0.25, kEps);
  advance(1.0);
  s = arm->state();
  EXPECT_EQ(arm->activity(), ArmActivity::kIdle);
  EXPECT_EQ(s.position, (std::vector<double>{0.5, 0.0}));
  EXPECT_EQ(s.velocity, (std::vector<double>{0.0, 0.0}));
}

TEST_F(ExampleArmTest, TrajectoryWithVelocitiesIsCubic) {
  const auto arm = makeArm();
  JointTrajectory t;
  t.points = {{std::chrono::seconds(1), {0.5, 0.0}, {0.0, 0.0}}};
  ASSERT_EQ(arm->commandTrajectory(t), CommandStatus::kAccepted);
  advance(0.5);
  const JointState s = arm->state();
  EXPECT_NEAR(s.position[0], 0.25, kEps);
  EXPECT_NEAR(s.velocity[0], 0.75, kEps);  // peak of a cubic from rest to rest
  advance(0.25);
  EXPECT_NEAR(arm->state().position[0], 0.5 * (3 * 0.5625 - 2 * 0.421875), kEps);
}

TEST_F(ExampleArmTest, DelayedTrajectoryHoldsUntilStart) {
  const auto arm = makeArm();
  JointTrajectory t;
  t.start = clock_.now() + milliseconds(500);
  t.points = {{std::chrono::seconds(1), {0.5, 0.0}, {}}};
  ASSERT_EQ(arm->commandTrajectory(t), CommandStatus::kAccepted);
  advance(0.25);
  EXPECT_EQ(arm->state().position[0], 0.0);
  EXPECT_EQ(arm->activity(), ArmActivity::kTrajectory);
  advance(0.75);
  EXPECT_NEAR(arm->state().position[0], 0.25, kEps);
}

TEST_F(ExampleArmTest, BadTrajectoriesAreRejected) {
  const auto arm = makeArm();
  using std::chrono::seconds;
  const auto status = [&](std::vector<JointWaypoint> pts) {
    return arm->commandTrajectory({Timestamp{0}, std::move(pts)});
  };
  EXPECT_EQ(status({}), CommandStatus::kRejectedInvalid);
  EXPECT_EQ(status({{milliseconds(100), {0.5, 0.0}, {}}}), CommandStatus::kRejectedLimits);
  EXPECT_EQ(status({{seconds(1), {0.5, 0.0}, {}}, {seconds(1), {0.6, 0.0}, {}}}),
            CommandStatus::kRejectedInvalid);
  EXPECT_EQ(status({{seconds(1), {0.5}, {}}}), CommandStatus::kRejectedInvalid);
  EXPECT_EQ(status({{seconds(1), {0.5, 0.0}, {0.1}}}), CommandStatus::kRejectedInvalid);
  EXPECT_EQ(status({{seconds(10), {3.5, 0.0}, {}}}), CommandStatus::kRejectedLimits);
  EXPECT_EQ(status({{seconds(1), {0.5, 0.0}, {2.0, 0.0}}}), CommandStatus::kRejectedLimits);
  EXPECT_EQ(status({{Duration{0}, {0.1, 0.0}, {}}}), CommandStatus::kRejectedLimits);
  EXPECT_EQ(arm->activity(), ArmActivity::kIdle);
  // A first point at time 0 equal to the current position is the start point.
  EXPECT_EQ(status({{Duration{0}, {0.0, 0.0}, {}}, {seconds(1), {0.5, 0.0}, {}}}),
            CommandStatus::kAccepted);
  advance(0.5);
  EXPECT_NEAR(arm->state().position[0], 0.25, kEps);
}

TEST_F(ExampleArmTest, PositionCommandArrivesOnTime) {
  const auto arm = makeArm();
  EXPECT_EQ(arm->commandPositions({{0.3, 0.1}, Duration{0}}), CommandStatus::kRejectedInvalid);
  EXPECT_EQ(arm->commandPositions({{0.3, 0.1}, milliseconds(100)}), CommandStatus::kRejectedLimits);
  ASSERT_EQ(arm->commandPositions({{0.3, 0.1}, milliseconds(500)}), CommandStatus::kAccepted);
  advance(0.25);
  const JointState s = arm->state();
  EXPECT_NEAR(s.position[0], 0.15, kEps);
  EXPECT_NEAR(s.position[1], 0.05, kEps);
  advance(0.3);
  EXPECT_EQ(arm->activity(), ArmActivity::kIdle);
  EXPECT_EQ(arm->state().position, (std::vector<double>{0.3, 0.1}));
}

TEST_F(ExampleArmTest, JointLimitFaultsUntilCleared) {
  const auto arm = makeArm({{"max_position", "0.1"}, {"velocity_timeout_s", "1"}});
  ASSERT_EQ(arm->commandVelocities(velocity({0.5, 0.0})), CommandStatus::kAccepted);
  advance(0.5);
  const JointState s = arm->state();
  EXPECT_EQ(arm->activity(), ArmActivity::kFaulted);
  EXPECT_EQ(s.position[0], 0.1);
  EXPECT_EQ(s.velocity, (std::vector<double>{0.0, 0.0}));
  const Fault f = arm->fault();
  EXPECT_EQ(f.code, FaultCode::kJointLimit);
  EXPECT_EQ(f.message, "joint 'joint_1' reached its upper limit 0.1 rad");
  EXPECT_EQ(arm->commandVelocities(velocity({-0.1, 0.0})), CommandStatus::kRejectedFault);
  EXPECT_EQ(arm->commandPositions({{0.0, 0.0}, std::chrono::seconds(1)}),
            CommandStatus::kRejectedFault);
  EXPECT_EQ(arm->commandTrajectory({Timestamp{0}, {{std::chrono::seconds(1), {0.0, 0.0}, {}}}}),
            CommandStatus::kRejectedFault);
  arm->stop();
  EXPECT_EQ(arm->activity(), ArmActivity::kFaulted);
  EXPECT_EQ(arm->clearFault(), CommandStatus::kAccepted);
  EXPECT_FALSE(arm->fault().active());
  EXPECT_EQ(arm->activity(), ArmActivity::kIdle);
  EXPECT_EQ(arm->commandVelocities(velocity({-0.1, 0.0})), CommandStatus::kAccepted);
  advance(0.2);
  EXPECT_LT(arm->state().position[0], 0.1);
}

}  // namespace
}  // namespace laserbt::drivers
