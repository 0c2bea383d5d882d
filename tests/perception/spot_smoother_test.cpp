#include "perception/spot_smoother.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <numbers>

namespace laserbt::perception {
namespace {

using std::chrono::milliseconds;

TEST(SpotSmoother, FirstMeasurementPassesThrough) {
  SpotSmoother s;
  const Eigen::Vector3d p(0.4, 0.1, 0.05);
  EXPECT_EQ(s.update(p, milliseconds(1000)), p);  // never starts at the origin
  EXPECT_TRUE(s.initialised());
}

TEST(SpotSmoother, StepResponseIsCriticallyDampedAtNineHertz) {
  SpotSmoother s(SmootherParams{.bandwidth_hz = 9.0, .reinit_gap_s = 0.2, .reinit_jump_m = 0.0});
  s.update(Eigen::Vector3d::Zero(), milliseconds(0));
  const Eigen::Vector3d target(0.1, -0.05, 0.02);
  const double w = 2.0 * std::numbers::pi * 9.0;
  double previous = 0.0;
  for (int k = 1; k <= 30; ++k) {  // 100 Hz loop
    const Eigen::Vector3d x = s.update(target, milliseconds(10 * k));
    const double t = 0.01 * k;
    const double expected = 0.1 * (1.0 - (1.0 + w * t) * std::exp(-w * t));
    EXPECT_NEAR(x.x(), expected, 1e-9) << "t = " << t;
    EXPECT_LE(x.x(), 0.1);  // critically damped: no overshoot
    EXPECT_GE(x.x(), previous);
    previous = x.x();
  }
  EXPECT_NEAR(previous, 0.1, 1e-4);
}

TEST(SpotSmoother, ResultDoesNotDependOnTheFrameRate) {
  SpotSmoother fast(SmootherParams{.reinit_jump_m = 0.0});
  SpotSmoother slow(SmootherParams{.reinit_jump_m = 0.0});
  fast.update(Eigen::Vector3d::Zero(), milliseconds(0));
  slow.update(Eigen::Vector3d::Zero(), milliseconds(0));
  const Eigen::Vector3d target(0.05, 0.0, 0.0);
  for (int k = 1; k <= 12; ++k) fast.update(target, milliseconds(10 * k));
  for (int k = 1; k <= 4; ++k) slow.update(target, milliseconds(30 * k));
  EXPECT_NEAR(fast.position().x(), slow.position().x(), 1e-12);
}

TEST(SpotSmoother, ReinitialisesAfterAGapInsteadOfGliding) {
  SpotSmoother s;
  s.update(Eigen::Vector3d(0.2, 0.0, 0.0), milliseconds(0));
  s.update(Eigen::Vector3d(0.2, 0.0, 0.0), milliseconds(33));
  const Eigen::Vector3d later(0.25, 0.02, 0.0);  // within the jump limit, after a 0.5 s loss
  EXPECT_EQ(s.update(later, milliseconds(533)), later);
  EXPECT_EQ(s.velocity(), Eigen::Vector3d::Zero());
}

TEST(SpotSmoother, ReinitialisesOnALargeJump) {
  SpotSmoother s(SmootherParams{.reinit_jump_m = 0.15});
  s.update(Eigen::Vector3d(0.2, 0.0, 0.0), milliseconds(0));
  const Eigen::Vector3d far(0.6, 0.3, 0.0);
  EXPECT_EQ(s.update(far, milliseconds(33)), far);
  const Eigen::Vector3d near(0.61, 0.3, 0.0);
  EXPECT_NE(s.update(near, milliseconds(66)), near);  // small moves are smoothed
}

TEST(SpotSmoother, IgnoresRepeatedStamps) {
  SpotSmoother s;
  s.update(Eigen::Vector3d(0.2, 0.0, 0.0), milliseconds(100));
  const Eigen::Vector3d x = s.update(Eigen::Vector3d(0.21, 0.0, 0.0), milliseconds(100));
  EXPECT_EQ(x, Eigen::Vector3d(0.2, 0.0, 0.0));
  s.reset();
  EXPECT_FALSE(s.initialised());
}

TEST(SpotSmoother, RejectsBadParameters) {
  try {
    SpotSmoother s(SmootherParams{.bandwidth_hz = -1.0});
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "SpotSmoother: bandwidth_hz must be > 0, got -1.000000");
  }
  EXPECT_THROW(SpotSmoother(SmootherParams{.reinit_gap_s = 0.0}), std::invalid_argument);
}

}  // namespace
}  // namespace laserbt::perception
