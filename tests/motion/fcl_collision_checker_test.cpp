#include "motion/fcl_collision_checker.h"

#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <random>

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

// The fast checker and FCL must agree on the same unpadded scene, except within a hair of
// contact where the two narrow phases round differently.
TEST(FclCollisionChecker, AgreesWithCollisionWorldOnRandomConfigurations) {
  const RobotModel m = RobotModel::reference();
  auto tree = std::make_shared<octomap::OcTree>(0.02);
  std::mt19937_64 rng(31);
  std::uniform_real_distribution<double> x(0.2, 0.7), y(-0.3, 0.3), z(0.0, 0.25);
  for (int i = 0; i < 300; ++i) tree->updateNode(octomap::point3d(x(rng), y(rng), z(rng)), true);
  CollisionWorldParams zero;
  zero.robot_padding = 0.0;
  zero.octree_padding = 0.0;
  CollisionWorld fast(m, zero);
  FclCollisionChecker fcl(m);
  for (const auto& b : referenceSceneBoxes()) {
    fast.addBox(b);
    fcl.addBox(b);
  }
  fast.setOccupancy(*tree);
  fcl.setOccupancy(tree);
  int collisions = 0, disagreements = 0;
  for (int k = 0; k < 1500; ++k) {
    const JointVector q = randomConfiguration(m, rng);
    const bool a = fast.inCollision(q);
    const bool b = fcl.inCollision(q);
    collisions += a;
    if (a != b) {
      ++disagreements;
      EXPECT_LT(std::abs(fast.distance(q, 1.0)), 1e-6) << q.transpose();
    }
  }
  EXPECT_GT(collisions, 150);  // the scene is not trivially free
  EXPECT_LE(disagreements, 3);
  EXPECT_EQ(fcl.checkCount(), 1500u);
}

TEST(FclCollisionChecker, FindsTableAndSelfCollisions) {
  const RobotModel m = RobotModel::reference();
  FclCollisionChecker fcl(m);
  for (const auto& b : referenceSceneBoxes()) fcl.addBox(b);
  EXPECT_FALSE(fcl.inCollision(referenceHomeConfiguration(m)));
  JointVector folded;
  folded << -1.12119, -0.275876, -2.79796, -2.8175, 1.52055, -1.16596;
  EXPECT_TRUE(fcl.inCollision(folded));
  JointVector down = referenceHomeConfiguration(m);
  down[1] += 1.0;  // shoulder forward: the gripper dives into the table
  EXPECT_TRUE(fcl.inCollision(down));
}

}  // namespace
}  // namespace laserbt::motion
