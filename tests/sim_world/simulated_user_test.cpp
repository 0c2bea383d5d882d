#include "drivers/sim/world/simulated_user.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>

namespace laserbt::drivers::sim::world {
namespace {

using std::chrono::milliseconds;

const Eigen::Vector3d kStart(0.45, 0.0, 0.0);

SimulatedUser makeUser(double tremor, std::uint64_t seed = 7) {
  UserParams p;
  p.tremor_amplitude = tremor;
  return SimulatedUser(p, {{"x_plus", Eigen::Vector3d(0.35, 0.45, 0.0)}}, kStart, seed);
}

double angleBetween(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0));
}

TEST(SimulatedUser, TurnFollowsTheMinimumJerkProfile) {
  SimulatedUser user = makeUser(0.0);
  const Eigen::Vector3d target(0.6, 0.3, 0.0);
  const Eigen::Vector2d g0 = user.gazeToward(kStart), g1 = user.gazeToward(target);
  user.turnTo(UserTarget::toward(target), Timestamp{0});
  const double angle = angleBetween(kStart - user.head(), target - user.head());
  const Duration T = user.turnEnd();
  EXPECT_EQ(T, user.turnDuration(angle));
  EXPECT_NEAR(toSeconds(T), 0.35 + 1.5 * angle, 1e-9);
  for (double x : {0.0, 0.1, 0.25, 0.5, 0.75, 0.9, 1.0}) {
    const double s = 10 * std::pow(x, 3) - 15 * std::pow(x, 4) + 6 * std::pow(x, 5);
    const Eigen::Vector2d expected = g0 + (g1 - g0) * s;
    const Eigen::Vector2d g = user.gaze(fromSeconds(toSeconds(T) * x));
    EXPECT_NEAR(g.x(), expected.x(), 1e-9) << x;
    EXPECT_NEAR(g.y(), expected.y(), 1e-9) << x;
  }
  EXPECT_TRUE(user.turning(T / 2));
  EXPECT_FALSE(user.turning(T));
  // Velocity vanishes at both ends (minimum jerk starts and stops smoothly).
  const Duration h = milliseconds(1);
  EXPECT_LT((user.gaze(h) - user.gaze(Timestamp{0})).norm(), 1e-6);
  EXPECT_LT((user.gaze(T) - user.gaze(T - h)).norm(), 1e-6);
}

TEST(SimulatedUser, ReachesTheTargetWithinTheTremorBound) {
  SimulatedUser user = makeUser(0.003);
  const Eigen::Vector3d target(0.3, -0.25, 0.0);
  user.turnTo(UserTarget::toward(target), Timestamp{0});
  double worst = 0.0;
  for (Timestamp t = user.turnEnd(); t < user.turnEnd() + milliseconds(5000);
       t += milliseconds(10)) {
    worst = std::max(worst, angleBetween(user.laserDirection(t), target - user.head()));
  }
  EXPECT_LE(worst, 0.003 * std::sqrt(2.0) + 1e-9);
  EXPECT_GT(worst, 0.001);  // it does tremble
}

TEST(SimulatedUser, TremorIsBoundedAndSeeded) {
  SimulatedUser a = makeUser(0.004, 1), b = makeUser(0.004, 1), c = makeUser(0.004, 2);
  double max_abs = 0.0, max_diff = 0.0;
  for (Timestamp t{0}; t < milliseconds(20000); t += milliseconds(7)) {
    const Eigen::Vector2d ta = a.tremor(t);
    EXPECT_EQ(ta, b.tremor(t));
    max_abs = std::max(max_abs, ta.cwiseAbs().maxCoeff());
    max_diff = std::max(max_diff, (ta - c.tremor(t)).norm());
  }
  EXPECT_LE(max_abs, 0.004);
  EXPECT_GT(max_abs, 0.002);
  EXPECT_GT(max_diff, 0.001);
}

TEST(SimulatedUser, LongerTurnsTakeLongerUpToTheMaximum) {
  SimulatedUser user = makeUser(0.0);
  EXPECT_EQ(user.turnDuration(0.0), milliseconds(350));
  EXPECT_LT(user.turnDuration(0.2), user.turnDuration(0.6));
  EXPECT_EQ(user.turnDuration(10.0), milliseconds(2500));
}

TEST(SimulatedUser, ButtonLookAwayAndOffTableTargets) {
  SimulatedUser user = makeUser(0.0);
  user.turnTo(UserTarget::onButton("x_plus"), Timestamp{0});
  const Eigen::Vector3d d = user.laserDirection(user.turnEnd());
  EXPECT_LT(angleBetween(d, Eigen::Vector3d(0.35, 0.45, 0.0) - user.head()), 1e-9);
  user.turnTo(UserTarget::lookAway(), user.turnEnd());
  EXPECT_GT(user.laserDirection(user.turnEnd()).z(), 0.4);  // up into the air
  user.turnTo(UserTarget::offTable(), user.turnEnd());
  const Eigen::Vector3d off = user.laserDirection(user.turnEnd());
  EXPECT_LT(angleBetween(off, UserParams{}.off_table_point - user.head()), 1e-9);
  try {
    user.turnTo(UserTarget::onButton("launch"), user.turnEnd());
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "SimulatedUser: unknown keyboard button 'launch'");
  }
}

TEST(SimulatedUser, ScriptStartsTurnsAtTheirTimes) {
  SimulatedUser user = makeUser(0.0);
  const Eigen::Vector3d a(0.6, 0.2, 0.0), b(0.3, -0.2, 0.0);
  user.setScript(
      {{milliseconds(3000), UserTarget::toward(b)}, {milliseconds(500), UserTarget::toward(a)}});
  for (Timestamp t{0}; t <= milliseconds(6000); t += milliseconds(10)) {
    user.step(t);
    if (t == milliseconds(2990)) {
      EXPECT_LT(angleBetween(user.laserDirection(t), a - user.head()), 1e-9);
    }
  }
  EXPECT_LT(angleBetween(user.laserDirection(milliseconds(6000)), b - user.head()), 1e-9);
}

TEST(SimulatedUser, ScriptWithAnUnknownButtonIsRejectedUpFront) {
  SimulatedUser user = makeUser(0.0);
  try {
    user.setScript({{milliseconds(100), UserTarget::onButton("x_plus")},
                    {milliseconds(900), UserTarget::onButton("warp")}});
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "SimulatedUser: script names unknown keyboard button 'warp'");
  }
}

TEST(SimulatedUser, RejectsBadParameters) {
  UserParams p;
  p.min_turn_s = 0.0;
  try {
    SimulatedUser user(p, {}, kStart, 1);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "SimulatedUser: min_turn_s must be > 0, got 0");
  }
}

}  // namespace
}  // namespace laserbt::drivers::sim::world
