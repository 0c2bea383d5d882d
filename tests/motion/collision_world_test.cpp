#include "motion/collision_world.h"

#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <random>
#include <stdexcept>

#include "motion/ik_solver.h"
#include "motion/reference_scene.h"

namespace laserbt::motion {
namespace {

JointVector randomConfiguration(const RobotModel& m, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  JointVector q;
  for (int i = 0; i < kArmDof; ++i) {
    q[i] = m.lowerLimits()[i] + unit(rng) * (m.upperLimits()[i] - m.lowerLimits()[i]);
  }
  return q;
}

Eigen::Vector3d randomPoint(std::mt19937_64& rng, double scale) {
  std::uniform_real_distribution<double> u(-scale, scale);
  return {u(rng), u(rng), u(rng)};
}

double pointBoxDistance(const Eigen::Vector3d& p, const Eigen::Vector3d& lo,
                        const Eigen::Vector3d& hi) {
  return (p - p.cwiseMax(lo).cwiseMin(hi)).norm();
}

JointVector topGraspAt(const RobotModel& m, const Eigen::Vector3d& p) {
  const IkSolver ik(m);
  std::vector<JointVector> solutions;
  EXPECT_EQ(ik.solveTopGrasp(p, referenceHomeConfiguration(m), solutions), IkStatus::kSuccess);
  return solutions.empty() ? JointVector::Zero() : solutions.front();
}

TEST(SegmentDistances, SegmentBoxMatchesDenseSampling) {
  std::mt19937_64 rng(17);
  for (int k = 0; k < 500; ++k) {
    const Eigen::Vector3d a = randomPoint(rng, 1.0), b = randomPoint(rng, 1.0);
    const Eigen::Vector3d c = randomPoint(rng, 0.5), h = randomPoint(rng, 0.3).cwiseAbs();
    double t = -1.0;
    const double exact = segmentBoxDistance(a, b, c - h, c + h, &t);
    double sampled = 1e9;
    for (int i = 0; i <= 4000; ++i) {
      sampled = std::min(sampled, pointBoxDistance(a + (b - a) * (i / 4000.0), c - h, c + h));
    }
    EXPECT_LE(exact, sampled + 1e-12);
    EXPECT_GE(exact, sampled - 1e-3);  // sampling step is below 1 mm
    EXPECT_NEAR(pointBoxDistance(a + (b - a) * t, c - h, c + h), exact, 1e-12);
  }
}

// Regression: a segment crossing two face planes at the same parameter (here x = 0 and y = 0 at
// t = 0.25) used to end the search early and miss the nearest point beyond.
TEST(SegmentDistances, SegmentBoxHandlesCoincidentPlaneCrossings) {
  const Eigen::Vector3d lo(0, 0, 0), hi(1, 1, 1);
  double t = 0.0;
  // beyond the corner (1, 1, 1): d^2 = 2 (4t - 2)^2 + (1 - 1.5t)^2, minimal at t = 35 / 68.5
  const double t_min = 35.0 / 68.5;
  const double d_min = std::sqrt(2 * std::pow(4 * t_min - 2, 2) + std::pow(1 - 1.5 * t_min, 2));
  EXPECT_NEAR(segmentBoxDistance({-1, -1, 2}, {3, 3, 0.5}, lo, hi, &t), d_min, 1e-12);
  EXPECT_NEAR(t, t_min, 1e-12);
}

TEST(SegmentDistances, SegmentSegmentMatchesDenseSampling) {
  std::mt19937_64 rng(18);
  for (int k = 0; k < 300; ++k) {
    const Eigen::Vector3d p0 = randomPoint(rng, 1.0), p1 = randomPoint(rng, 1.0);
    const Eigen::Vector3d q0 = randomPoint(rng, 1.0);
    const Eigen::Vector3d q1 = k % 10 == 0 ? q0 : randomPoint(rng, 1.0);  // some points
    double s = 0, t = 0;
    const double exact = segmentSegmentDistance(p0, p1, q0, q1, &s, &t);
    double sampled = 1e9;
    for (int i = 0; i <= 300; ++i) {
      const Eigen::Vector3d p = p0 + (p1 - p0) * (i / 300.0);
      double u = 0;
      sampled = std::min(sampled, segmentSegmentDistance(p, p, q0, q1, &u, nullptr));
    }
    EXPECT_LE(exact, sampled + 1e-12);
    EXPECT_GE(exact, sampled - 1e-2);
    EXPECT_NEAR(((p0 + (p1 - p0) * s) - (q0 + (q1 - q0) * t)).norm(), exact, 1e-12);
  }
}

TEST(CollisionWorld, HomeIsFreeAndTheBaseStandsOnTheTable) {
  const RobotModel m = RobotModel::reference();
  CollisionWorld world(m);
  for (const auto& b : referenceSceneBoxes()) world.addBox(b);
  const JointVector home = referenceHomeConfiguration(m);
  EXPECT_FALSE(world.inCollision(home));
  EXPECT_GT(world.distance(home, 1.0), 0.05);
  EXPECT_EQ(world.checkCount(), 1u);
}

TEST(CollisionWorld, ToolThroughTheTableTopCollidesWithTheTable) {
  const RobotModel m = RobotModel::reference();
  CollisionWorld world(m);
  for (const auto& b : referenceSceneBoxes()) world.addBox(b);
  const CollisionReport report = world.check(topGraspAt(m, {0.5, 0.1, -0.01}));
  EXPECT_TRUE(report.collision);
  EXPECT_EQ(report.obstacle, "table");
  EXPECT_TRUE(report.robot_link == "left_jaw" || report.robot_link == "right_jaw")
      << report.robot_link;
  // 2 cm above the table top the jaw tips (5 mm beyond the tool) and the 5 mm padding clear it
  EXPECT_FALSE(world.inCollision(topGraspAt(m, {0.5, 0.1, 0.02})));
}

TEST(CollisionWorld, SelfCollisionOutsideAllowedPairs) {
  const RobotModel m = RobotModel::reference();
  JointVector folded;  // the gripper folded back into the upper arm
  folded << -1.12119, -0.275876, -2.79796, -2.8175, 1.52055, -1.16596;
  CollisionWorld world(m);
  const CollisionReport report = world.check(folded);
  ASSERT_TRUE(report.collision);
  const int a = m.linkIndex(report.robot_link), b = m.linkIndex(report.obstacle);
  ASSERT_GE(a, 0);
  ASSERT_GE(b, 0);
  EXPECT_FALSE(m.collisionAllowed(a, b));
  CollisionWorldParams no_self;
  no_self.self_collision = false;
  EXPECT_FALSE(CollisionWorld(m, no_self).inCollision(folded));
}

TEST(CollisionWorld, OccupancyVoxelsArePadded) {
  const RobotModel m = RobotModel::reference();
  octomap::OcTree tree(0.02);
  // a 2 cm voxel on the table (top at z = 0.02); the closed jaws come down over it with their
  // tips (5 mm beyond the tool, radius 1 cm) 1.5 cm above its top
  tree.updateNode(octomap::point3d(0.51f, 0.01f, 0.01f), true);
  const JointVector q = topGraspAt(m, {0.51, 0.01, 0.04});
  CollisionWorldParams unpadded;
  unpadded.robot_padding = 0.0;
  unpadded.octree_padding = 0.0;
  unpadded.gripper_position = 0.0;
  CollisionWorld bare(m, unpadded);
  bare.setOccupancy(tree);
  EXPECT_EQ(bare.voxelCount(), 1u);
  EXPECT_FALSE(bare.inCollision(q));
  EXPECT_NEAR(bare.distance(q, 1.0), 0.015, 1e-4);  // octomap stores floats
  CollisionWorldParams padded;
  padded.gripper_position = 0.0;
  padded.robot_padding = 0.005;
  padded.octree_padding = 0.015;
  CollisionWorld world(m, padded);
  world.setOccupancy(tree);
  const CollisionReport report = world.check(q);
  EXPECT_TRUE(report.collision);
  EXPECT_EQ(report.obstacle, "occupancy map");
  EXPECT_TRUE(world.pointInObstacle({0.51, 0.01, 0.01}));
  EXPECT_FALSE(world.pointInObstacle({0.51, 0.01, 0.06}));
}

TEST(CollisionWorld, DistanceIsConsistentWithCollisionAndWitnessPoints) {
  const RobotModel m = RobotModel::reference();
  CollisionWorld world(m);
  for (const auto& b : referenceSceneBoxes()) world.addBox(b);
  std::vector<Eigen::AlignedBox3d> voxels;
  for (int i = 0; i < 5; ++i) {
    const Eigen::Vector3d c(0.3 + 0.02 * i, -0.1, 0.01);
    voxels.emplace_back(c - Eigen::Vector3d::Constant(0.01), c + Eigen::Vector3d::Constant(0.01));
  }
  world.setOccupiedVoxels(voxels);
  std::mt19937_64 rng(23);
  int free = 0;
  for (int k = 0; k < 2000; ++k) {
    const JointVector q = randomConfiguration(m, rng);
    DistanceResult nearest;
    const double d = world.distance(q, 10.0, &nearest);
    if (std::abs(d) < 1e-9) continue;
    EXPECT_EQ(world.inCollision(q), d < 0.0) << "d = " << d;
    if (d > 0.0) {
      ++free;
      EXPECT_NEAR((nearest.robot_point - nearest.other_point).norm(), d, 1e-9);
    }
  }
  EXPECT_GT(free, 500);
  // capped: nothing nearer than max_distance reports max_distance
  const JointVector home = referenceHomeConfiguration(m);
  EXPECT_DOUBLE_EQ(world.distance(home, 0.01), 0.01);
}

TEST(CollisionWorld, ReportsSetupMistakes) {
  const RobotModel m = RobotModel::reference();
  CollisionWorldParams bad;
  bad.octree_padding = -0.01;
  try {
    CollisionWorld w(m, bad);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(),
                 "CollisionWorld: paddings must be >= 0, got robot 0.005000, box 0.000000, octree "
                 "-0.010000");
  }
  CollisionWorld world(m);
  CollisionBox box;
  box.name = "shelf";
  box.size = {0.2, 0.0, 0.1};
  try {
    world.addBox(box);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(),
                 "CollisionWorld: box 'shelf' needs a positive size, got 0.200000 x 0.000000 x "
                 "0.100000 m");
  }
  box.size = {0.2, 0.2, 0.1};
  box.ignored_links = {"elbow"};
  try {
    world.addBox(box);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "CollisionWorld: box 'shelf' ignores unknown link 'elbow'");
  }
}

}  // namespace
}  // namespace laserbt::motion
