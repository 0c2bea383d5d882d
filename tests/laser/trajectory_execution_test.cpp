#include "bt_nodes/laser/trajectory_execution.h"

#include <gtest/gtest.h>

#include <cmath>

namespace laserbt::laser {
namespace {

using drivers::CommandStatus;

// An arm that records what it is told.
class RecordingArm final : public drivers::Arm {
 public:
  explicit RecordingArm(int joints = motion::kArmDof) : joints_(joints) {}
  drivers::ArmInfo info() const override {
    drivers::ArmInfo i;
    for (int j = 0; j < joints_; ++j) i.joint_names.push_back("j" + std::to_string(j));
    return i;
  }
  void readState(drivers::JointState&) override {}
  CommandStatus commandPositions(const drivers::JointPositionCommand&) override {
    return CommandStatus::kUnsupported;
  }
  CommandStatus commandVelocities(const drivers::JointVelocityCommand&) override {
    return CommandStatus::kUnsupported;
  }
  CommandStatus commandTrajectory(const drivers::JointTrajectory& t) override {
    trajectories.push_back(t);
    return answer;
  }
  void stop() override { ++stops; }
  drivers::ArmActivity activity() override { return drivers::ArmActivity::kIdle; }
  drivers::Fault fault() override { return {}; }
  CommandStatus clearFault() override { return CommandStatus::kAccepted; }

  std::vector<drivers::JointTrajectory> trajectories;
  int stops = 0;
  CommandStatus answer = CommandStatus::kAccepted;

 private:
  int joints_;
};

motion::Trajectory straightMove() {
  motion::JointVector a = motion::JointVector::Zero();
  motion::JointVector b = a;
  b[0] = 1.0;
  b[2] = -0.5;
  return motion::Trajectory::fromPath({a, b}, motion::JointVector::Constant(1.0),
                                      motion::JointVector::Constant(2.0));
}

TEST(TrajectoryExecutionTest, SendsTheTrajectorySampledFromNow) {
  RecordingArm arm;
  ManualClock clock(std::chrono::seconds(5));
  TrajectoryExecution exec(arm, clock);
  const auto traj = straightMove();
  ASSERT_EQ(exec.start(traj), CommandStatus::kAccepted);
  ASSERT_EQ(arm.trajectories.size(), 1u);
  const auto& sent = arm.trajectories[0];
  EXPECT_EQ(sent.start, clock.now());
  ASSERT_GE(sent.points.size(), 3u);
  EXPECT_EQ(sent.points.front().time_from_start, Duration{0});
  EXPECT_NEAR(toSeconds(sent.points.back().time_from_start), traj.duration(), 1e-9);
  EXPECT_NEAR(toSeconds(sent.points[1].time_from_start), 0.01, 1e-9);
  EXPECT_DOUBLE_EQ(sent.points.back().position[0], 1.0);
  EXPECT_DOUBLE_EQ(sent.points.back().position[2], -0.5);
  EXPECT_DOUBLE_EQ(sent.points.back().velocity[0], 0.0);
  EXPECT_TRUE(exec.running());
  clock.advance(fromSeconds(traj.duration() + 0.001));
  EXPECT_FALSE(exec.running());
}

TEST(TrajectoryExecutionTest, StopDeceleratesOnThePlannedPath) {
  RecordingArm arm;
  ManualClock clock;
  TrajectoryExecution exec(arm, clock);
  const auto traj = straightMove();
  ASSERT_EQ(exec.start(traj), CommandStatus::kAccepted);
  const double t_stop = traj.duration() / 2;
  clock.advance(fromSeconds(t_stop));
  exec.stop();
  ASSERT_EQ(arm.trajectories.size(), 2u);
  EXPECT_EQ(arm.stops, 0);
  const auto& stop = arm.trajectories[1];
  EXPECT_EQ(stop.start, clock.now());
  // It starts where the motion is and ends at rest before the planned end, on the straight path.
  const auto here = traj.sample(t_stop);
  EXPECT_NEAR(stop.points.front().position[0], here.position[0], 1e-9);
  const auto& last = stop.points.back();
  for (double v : last.velocity) EXPECT_NEAR(v, 0.0, 1e-9);
  EXPECT_LT(last.position[0], 1.0);
  EXPECT_GT(last.position[0], here.position[0]);
  EXPECT_NEAR(last.position[2], -0.5 * last.position[0], 1e-9);
  EXPECT_LT(toSeconds(last.time_from_start), traj.duration() - t_stop);
  EXPECT_TRUE(exec.running());
  clock.advance(last.time_from_start + std::chrono::milliseconds(1));
  EXPECT_FALSE(exec.running());
}

TEST(TrajectoryExecutionTest, RefusedStopFallsBackToTheDriversOwnStop) {
  RecordingArm arm;
  ManualClock clock;
  TrajectoryExecution exec(arm, clock);
  ASSERT_EQ(exec.start(straightMove()), CommandStatus::kAccepted);
  clock.advance(std::chrono::milliseconds(300));
  arm.answer = CommandStatus::kRejectedFault;
  exec.stop();
  EXPECT_EQ(arm.stops, 1);
  EXPECT_FALSE(exec.running());
}

TEST(TrajectoryExecutionTest, RejectedStartLeavesNothingRunning) {
  RecordingArm arm;
  arm.answer = CommandStatus::kRejectedLimits;
  ManualClock clock;
  TrajectoryExecution exec(arm, clock);
  EXPECT_EQ(exec.start(straightMove()), CommandStatus::kRejectedLimits);
  EXPECT_FALSE(exec.running());
  exec.stop();
  EXPECT_EQ(arm.trajectories.size(), 1u);
  EXPECT_EQ(exec.start(motion::Trajectory()), CommandStatus::kRejectedInvalid);
}

TEST(TrajectoryExecutionTest, WrongJointCountIsASetupError) {
  RecordingArm arm(4);
  ManualClock clock;
  try {
    TrajectoryExecution exec(arm, clock);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "the arm driver has 4 joints; the planner plans 6");
  }
}

}  // namespace
}  // namespace laserbt::laser
