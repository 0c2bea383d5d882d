#include "motion/trajectory.h"

#include <gtest/gtest.h>

#include <random>
#include <stdexcept>

namespace laserbt::motion {
namespace {

JointVector limits(double v) { return JointVector::Constant(v); }

JointVector joint1(double value) {
  JointVector q = JointVector::Zero();
  q[0] = value;
  return q;
}

/// Distance of q from the polyline.
double distanceToPath(const std::vector<JointVector>& path, const JointVector& q) {
  double best = 1e9;
  for (std::size_t k = 0; k + 1 < path.size(); ++k) {
    const JointVector d = path[k + 1] - path[k];
    const double s = std::clamp((q - path[k]).dot(d) / d.squaredNorm(), 0.0, 1.0);
    best = std::min(best, (path[k] + s * d - q).norm());
  }
  return best;
}

std::vector<JointVector> randomPath(std::mt19937_64& rng, int points) {
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  std::vector<JointVector> path;
  for (int k = 0; k < points; ++k) {
    JointVector q;
    for (int i = 0; i < kArmDof; ++i) q[i] = u(rng);
    path.push_back(q);
  }
  return path;
}

TEST(Trajectory, TrapezoidDurationMatchesHandComputation) {
  const Trajectory t = Trajectory::fromPath({joint1(0.0), joint1(1.0)}, limits(1.3), limits(3.0));
  const double ta = 1.3 / 3.0;
  const double tc = (1.0 - 1.3 * ta) / 1.3;
  EXPECT_NEAR(t.duration(), 2 * ta + tc, 1e-12);
  EXPECT_NEAR(t.sample(ta + 0.5 * tc).velocity[0], 1.3, 1e-12);
  EXPECT_NEAR(t.sample(0.5 * t.duration()).position[0], 0.5, 1e-12);
}

TEST(Trajectory, TriangleDurationMatchesHandComputation) {
  const Trajectory t = Trajectory::fromPath({joint1(0.0), joint1(0.1)}, limits(1.3), limits(3.0));
  EXPECT_NEAR(t.duration(), 2.0 * std::sqrt(0.1 / 3.0), 1e-12);
  EXPECT_NEAR(t.sample(t.duration() / 2).velocity[0], 3.0 * std::sqrt(0.1 / 3.0), 1e-12);
}

TEST(Trajectory, StaysWithinLimitsAndOnThePath) {
  std::mt19937_64 rng(8);
  JointVector vmax, amax;
  vmax << 1.3, 1.3, 1.5, 2.0, 2.0, 2.5;
  amax << 3.0, 3.0, 4.0, 6.0, 6.0, 8.0;
  for (int k = 0; k < 20; ++k) {
    const auto path = randomPath(rng, 2 + k % 4);
    const Trajectory t = Trajectory::fromPath(path, vmax, amax);
    EXPECT_TRUE(t.sample(0.0).position.isApprox(path.front()));
    EXPECT_TRUE(t.sample(t.duration()).position.isApprox(path.back()));
    EXPECT_EQ(t.sample(0.0).velocity.norm(), 0.0);
    const double dt = 1e-3;
    TrajectorySample prev = t.sample(0.0);
    for (double time = dt; time <= t.duration() + dt; time += dt) {
      const TrajectorySample s = t.sample(time);
      EXPECT_TRUE((s.velocity.cwiseAbs().array() <= vmax.array() + 1e-9).all());
      EXPECT_TRUE((s.acceleration.cwiseAbs().array() <= amax.array() + 1e-9).all());
      EXPECT_LT(distanceToPath(path, s.position), 1e-9);
      // positions integrate the velocities
      const double h = s.time - prev.time;
      if (h > 0) {
        EXPECT_LT((s.position - prev.position - 0.5 * h * (s.velocity + prev.velocity)).norm(),
                  1e-2 * h);
      }
      prev = s;
    }
  }
}

TEST(Trajectory, StopDeceleratesWithinLimitsAndStaysOnPath) {
  std::mt19937_64 rng(9);
  const JointVector vmax = limits(1.5), amax = limits(4.0);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int k = 0; k < 100; ++k) {
    const auto path = randomPath(rng, 3);
    const Trajectory t = Trajectory::fromPath(path, vmax, amax);
    const double stop_time = unit(rng) * t.duration();
    const Trajectory s = t.stoppedAt(stop_time);
    const TrajectorySample before = t.sample(stop_time);
    // continuous at the stop request
    EXPECT_LT((s.sample(stop_time).position - before.position).norm(), 1e-9);
    EXPECT_LT((s.sample(stop_time).velocity - before.velocity).norm(), 1e-9);
    EXPECT_LE(s.duration(), t.duration() + 1e-9);
    // at rest at the end, decelerating within the limits, on the path
    EXPECT_LT(s.sample(s.duration()).velocity.norm(), 1e-9);
    for (double time = stop_time; time <= s.duration(); time += 1e-3) {
      const TrajectorySample x = s.sample(time);
      EXPECT_TRUE((x.acceleration.cwiseAbs().array() <= amax.array() + 1e-9).all());
      EXPECT_LE(x.velocity.norm(), before.velocity.norm() + 1e-9);
      EXPECT_LT(distanceToPath(path, x.position), 1e-9);
    }
    // a stop at full speed takes |v| / a on the fastest joint at most
    const double bound = (before.velocity.cwiseAbs().array() / amax.array()).maxCoeff();
    EXPECT_LE(s.duration() - stop_time, bound + 1e-9);
    EXPECT_GE(s.duration() - stop_time, bound - 1e-9);
  }
}

TEST(Trajectory, StopAtRestOrAfterTheEndChangesNothing) {
  const Trajectory t = Trajectory::fromPath({joint1(0.0), joint1(1.0)}, limits(1.0), limits(2.0));
  EXPECT_DOUBLE_EQ(t.stoppedAt(t.duration() + 1.0).duration(), t.duration());
  EXPECT_DOUBLE_EQ(t.stoppedAt(0.0).duration(), 0.0);
}

TEST(Trajectory, SinglePointIsAtRest) {
  const Trajectory t = Trajectory::fromPath({joint1(0.3), joint1(0.3)}, limits(1.0), limits(2.0));
  EXPECT_EQ(t.duration(), 0.0);
  EXPECT_EQ(t.waypoints().size(), 1u);
  EXPECT_DOUBLE_EQ(t.sample(5.0).position[0], 0.3);
}

TEST(Trajectory, RejectsBadInput) {
  try {
    Trajectory::fromPath({}, limits(1.0), limits(1.0));
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "Trajectory::fromPath: empty path");
  }
  JointVector v = limits(1.0);
  v[2] = 0.0;
  try {
    Trajectory::fromPath({joint1(0.0), joint1(1.0)}, v, limits(1.0));
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(),
                 "Trajectory::fromPath: joint 3 needs positive limits, got velocity 0.000000 "
                 "rad/s, acceleration 1.000000 rad/s^2");
  }
}

}  // namespace
}  // namespace laserbt::motion
