#include "motion/twist_controller.h"

#include <gtest/gtest.h>

#include <stdexcept>

#include "motion/reference_scene.h"

namespace laserbt::motion {
namespace {

constexpr double kPeriod = 0.002;  // 500 Hz

/// A perfect velocity-controlled arm on simulated time.
class TwistControllerTest : public ::testing::Test {
 protected:
  TwistControllerTest() {
    for (const auto& b : referenceSceneBoxes()) world_.addBox(b);
    q_ = referenceHomeConfiguration(model_);
  }

  TwistStepResult tick() {
    clock_.advance(fromSeconds(kPeriod));
    const TwistStepResult r = controller_.step(clock_.now(), q_);
    q_ += r.velocity * kPeriod;
    return r;
  }

  /// Sends `cmd` (re-stamped now) every 20 ms, like a behaviour tree ticking at 50 Hz.
  TwistStepResult jog(TwistCommand cmd, int step) {
    if (step % 10 == 0) {
      cmd.stamp = clock_.now();
      controller_.setCommand(cmd);
    }
    return tick();
  }

  static TwistCommand linear(const Eigen::Vector3d& v) {
    TwistCommand c;
    c.linear = v;
    return c;
  }

  const RobotModel model_ = RobotModel::reference();
  CollisionWorld world_{model_};
  ManualClock clock_;
  TwistController controller_{model_, &world_};
  JointVector q_;
};

TEST_F(TwistControllerTest, KeepsTheToolOnAStraightLineOverTenCentimetres) {
  for (const Eigen::Vector3d& dir :
       {Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, -1, 0), Eigen::Vector3d(0.6, 0.0, -0.8),
        Eigen::Vector3d(-1, 1, 1).normalized()}) {
    q_ = referenceHomeConfiguration(model_);
    controller_.reset();
    const Eigen::Isometry3d X0 = model_.toolPose(q_);
    double worst = 0.0, travelled = 0.0, worst_angle = 0.0;
    for (int k = 0; travelled < 0.1 && k < 10000; ++k) {
      jog(linear(0.025 * dir), k);
      const Eigen::Isometry3d X = model_.toolPose(q_);
      const Eigen::Vector3d d = X.translation() - X0.translation();
      travelled = d.dot(dir);
      worst = std::max(worst, (d - travelled * dir).norm());
      worst_angle =
          std::max(worst_angle, Eigen::AngleAxisd(X.linear() * X0.linear().transpose()).angle());
    }
    EXPECT_GE(travelled, 0.1) << dir.transpose();
    EXPECT_LT(worst, 0.002) << dir.transpose();
    EXPECT_LT(worst_angle, 0.002) << dir.transpose();
  }
}

TEST_F(TwistControllerTest, SlowsDownBeforeASingularityAndHalts) {
  // sideways along +y, beyond the table edge: the elbow stretches out
  const double commanded = 0.05;
  double speed_in_band = 0.0, max_cond = 0.0;
  bool slowed = false;
  TwistStepResult r;
  Eigen::Vector3d prev = model_.toolPose(q_).translation();
  const auto& p = controller_.params();
  const double mid = 0.5 * (p.singularity_slowdown_threshold + p.singularity_halt_threshold);
  for (int k = 0; k < 10000; ++k) {
    r = jog(linear({0, commanded, 0}), k);
    const Eigen::Vector3d x = model_.toolPose(q_).translation();
    const double speed = (x - prev).norm() / kPeriod;
    prev = x;
    max_cond = std::max(max_cond, r.condition_number);
    if (r.limits & kTwistSingularity) slowed = true;
    if (speed_in_band == 0.0 && r.condition_number > mid) speed_in_band = speed;
  }
  EXPECT_TRUE(slowed);
  EXPECT_GT(speed_in_band, 0.0);
  EXPECT_LT(speed_in_band, 0.6 * commanded);  // half-way into the band: well below command
  EXPECT_LT(r.velocity.norm(), 1e-3);         // at rest ...
  EXPECT_LT(max_cond, p.singularity_halt_threshold + 1.0);  // ... before the halt threshold
  // moving away from the singularity is not slowed
  for (int k = 0; k < 50; ++k) r = jog(linear({0, -commanded, 0}), k);
  EXPECT_FALSE(r.limits & kTwistSingularity);
  EXPECT_GT(r.velocity.norm(), 1e-3);
}

TEST_F(TwistControllerTest, StopsAtAJointLimit) {
  TwistCommand yaw;
  yaw.angular = Eigen::Vector3d(0, 0, -0.5);  // about the tool axis: joint 6 turns
  bool flagged = false;
  TwistStepResult r;
  for (int k = 0; k < 8000; ++k) {
    r = jog(yaw, k);
    flagged = flagged || (r.limits & kTwistJointLimit);
    ASSERT_TRUE(model_.withinLimits(q_)) << "step " << k << ": " << q_.transpose();
  }
  EXPECT_TRUE(flagged);
  const double limit =
      std::abs(q_[5] - model_.upperLimits()[5]) < std::abs(q_[5] - model_.lowerLimits()[5])
          ? model_.upperLimits()[5]
          : model_.lowerLimits()[5];
  EXPECT_LT(std::abs(q_[5] - limit), 0.01);
  EXPECT_LT(r.velocity.norm(), 1e-3);
}

TEST_F(TwistControllerTest, StopsBeforeTheTable) {
  bool flagged = false;
  TwistStepResult r;
  for (int k = 0; k < 8000; ++k) {
    r = jog(linear({0, 0, -0.05}), k);
    flagged = flagged || (r.limits & kTwistCollision);
    ASSERT_FALSE(world_.inCollision(q_)) << "step " << k;
  }
  EXPECT_TRUE(flagged);
  const double z = model_.toolPose(q_).translation().z();
  EXPECT_GT(z, 0.0);
  EXPECT_LT(z, 0.03);  // it got close: the jaw tips 5 mm below the tool, 5 mm padding
  EXPECT_LT(r.velocity.norm(), 1e-4);
  EXPECT_LT(r.obstacle_distance, 1e-3);
  // moving away from the table is not slowed
  for (int k = 0; k < 100; ++k) r = jog(linear({0, 0, 0.05}), k);
  EXPECT_FALSE(r.limits & kTwistCollision);
  EXPECT_GT(r.velocity.norm(), 1e-2);
}

TEST_F(TwistControllerTest, StopsWithinTheWatchdogTimeWhenCommandsStop) {
  TwistCommand cmd = linear({0.0, 0.1, 0.0});
  cmd.stamp = clock_.now();
  controller_.setCommand(cmd);
  const Timestamp sent = clock_.now();
  TwistStepResult r;
  JointVector fastest = JointVector::Zero();
  while (toSeconds(clock_.now() - sent) < 0.09) {
    r = tick();
    EXPECT_FALSE(r.limits & kTwistWatchdog);
    fastest = fastest.cwiseMax(r.velocity.cwiseAbs());
  }
  EXPECT_GT(r.velocity.norm(), 0.05);  // it was moving
  // once stale, the arm decelerates within the acceleration limits and rests
  const double decel = (fastest.array() / model_.maxAccelerations().array()).maxCoeff();
  double at_rest = -1.0;
  for (int k = 0; k < 200 && at_rest < 0.0; ++k) {
    r = tick();
    if (r.velocity.norm() == 0.0) at_rest = toSeconds(clock_.now() - sent);
  }
  ASSERT_GT(at_rest, 0.0);
  EXPECT_TRUE(r.limits & kTwistWatchdog);
  EXPECT_LE(at_rest, controller_.params().watchdog_timeout + decel + 2 * kPeriod);
  EXPECT_GT(at_rest, controller_.params().watchdog_timeout);
}

TEST_F(TwistControllerTest, AStaleCommandNeverMovesTheArm) {
  TwistCommand cmd = linear({0.05, 0.0, 0.0});
  cmd.stamp = clock_.now();
  clock_.advance(fromSeconds(0.2));
  controller_.setCommand(cmd);
  for (int k = 0; k < 100; ++k) EXPECT_EQ(tick().velocity.norm(), 0.0);
}

TEST_F(TwistControllerTest, RespectsAccelerationLimits) {
  TwistCommand cmd = linear({0.1, -0.1, 0.05});
  cmd.angular = {0.0, 0.0, 0.5};
  JointVector prev = JointVector::Zero();
  bool limited = false;
  for (int k = 0; k < 300; ++k) {
    const TwistStepResult r = jog(cmd, k);
    limited = limited || (r.limits & kTwistAccelerationLimit);
    EXPECT_TRUE(((r.velocity - prev).cwiseAbs().array() <=
                 model_.maxAccelerations().array() * kPeriod + 1e-12)
                    .all());
    EXPECT_TRUE((r.velocity.cwiseAbs().array() <= model_.maxVelocities().array() + 1e-12).all());
    prev = r.velocity;
  }
  EXPECT_TRUE(limited);
}

TEST_F(TwistControllerTest, YawsAboutTheToolAxisInPlace) {
  TwistCommand yaw;
  yaw.angular = Eigen::Vector3d(0, 0, 0.25);
  const Eigen::Isometry3d X0 = model_.toolPose(q_);
  for (int k = 0; k < 500; ++k) jog(yaw, k);  // 1 s
  const Eigen::Isometry3d X = model_.toolPose(q_);
  EXPECT_LT((X.translation() - X0.translation()).norm(), 1e-3);
  EXPECT_LT((X.linear().col(2) - X0.linear().col(2)).norm(), 1e-3);  // still pointing down
  const double turned = Eigen::AngleAxisd(X0.linear().transpose() * X.linear()).angle();
  EXPECT_GT(turned, 0.2);
}

TEST(TwistControllerParams, RejectsInconsistentThresholds) {
  const RobotModel model = RobotModel::reference();
  TwistControllerParams params;
  params.singularity_halt_threshold = 10.0;
  try {
    TwistController c(model, nullptr, params);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(),
                 "TwistController: need 1 <= singularity_slowdown_threshold < "
                 "singularity_halt_threshold, got 50.000000 and 10.000000");
  }
  params = {};
  params.watchdog_timeout = 0.0;
  EXPECT_THROW(TwistController(model, nullptr, params), std::invalid_argument);
}

}  // namespace
}  // namespace laserbt::motion
