#include "motion/planner.h"

#include <gtest/gtest.h>

#include <random>
#include <stdexcept>

#include "motion/collision_world.h"
#include "motion/fcl_collision_checker.h"
#include "motion/reference_scene.h"

namespace laserbt::motion {
namespace {

CollisionBox wall() {
  CollisionBox box;
  box.name = "wall";
  box.X_BaseBox.translation() = Eigen::Vector3d(0.5, 0.15, 0.175);
  box.size = Eigen::Vector3d(0.4, 0.04, 0.35);
  return box;
}

class PlannerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    seedPlanningRandomness(1);
    for (const auto& b : referenceSceneBoxes()) {
      world_.addBox(b);
      fcl_.addBox(b);
    }
    world_.addBox(wall());
    fcl_.addBox(wall());
    std::vector<Eigen::AlignedBox3d> voxels;  // a 2 cm-voxel object on the table
    for (double x = 0.25; x < 0.33; x += 0.02) {
      for (double y = -0.25; y < -0.17; y += 0.02) {
        for (double z = 0.0; z < 0.12; z += 0.02) {
          voxels.emplace_back(Eigen::Vector3d(x, y, z),
                              Eigen::Vector3d(x + 0.02, y + 0.02, z + 0.02));
        }
      }
    }
    world_.setOccupiedVoxels(voxels);
    home_ = referenceHomeConfiguration(model_);
  }

  /// Every millisecond of the trajectory is free in the planning world, and free in FCL's
  /// (unpadded, no voxels) view of the boxes.
  void expectCollisionFree(const Trajectory& t) {
    ASSERT_FALSE(t.empty());
    for (double time = 0.0; time <= t.duration() + 1e-3; time += 1e-3) {
      const JointVector q = t.sample(time).position;
      ASSERT_FALSE(world_.inCollision(q)) << "t = " << time << ": " << world_.describeCollision(q);
      ASSERT_FALSE(fcl_.inCollision(q)) << "t = " << time;
    }
  }

  const RobotModel model_ = RobotModel::reference();
  CollisionWorld world_{model_};
  FclCollisionChecker fcl_{model_};
  JointVector home_;
};

TEST_F(PlannerTest, PlansAroundTheWallAndThePathNeverCollidesWhenDenselyRechecked) {
  const Planner planner(model_, world_);
  const PlanResult r = planner.plan(home_, PlanTarget::topGrasp({0.5, 0.3, 0.05}));
  ASSERT_EQ(r.status, PlanStatus::kSuccess) << r.reason;
  EXPECT_TRUE(r.reason.empty());
  EXPECT_FALSE(r.direct);  // the straight joint line crosses the wall
  EXPECT_GE(r.path.size(), 3u);
  expectCollisionFree(r.trajectory);
  const Eigen::Isometry3d X =
      model_.toolPose(r.trajectory.sample(r.trajectory.duration()).position);
  EXPECT_LT((X.translation() - Eigen::Vector3d(0.5, 0.3, 0.05)).norm(), 1e-6);
  EXPECT_LT((X.linear().col(2) + Eigen::Vector3d::UnitZ()).norm(), 1e-6);
}

TEST_F(PlannerTest, RandomTargetsOverTheTableGiveCollisionFreeTimedPaths) {
  const Planner planner(model_, world_);
  std::mt19937_64 rng(77);
  std::uniform_real_distribution<double> x(0.15, 0.75), y(-0.35, 0.35), z(0.02, 0.4);
  int planned = 0;
  JointVector start = home_;
  for (int k = 0; k < 25; ++k) {
    const Eigen::Vector3d p(x(rng), y(rng), z(rng));
    const PlanResult r = planner.plan(start, PlanTarget::topGrasp(p));
    if (r.status == PlanStatus::kGoalInCollision) continue;  // target in the wall or object
    ASSERT_EQ(r.status, PlanStatus::kSuccess) << p.transpose() << ": " << r.reason;
    expectCollisionFree(r.trajectory);
    for (double t = 0.0; t <= r.trajectory.duration(); t += 5e-3) {
      const TrajectorySample s = r.trajectory.sample(t);
      EXPECT_TRUE((s.velocity.cwiseAbs().array() <= model_.maxVelocities().array() + 1e-9).all());
      EXPECT_TRUE(
          (s.acceleration.cwiseAbs().array() <= model_.maxAccelerations().array() + 1e-9).all());
    }
    start = r.path.back();
    ++planned;
  }
  EXPECT_GE(planned, 18);
}

TEST_F(PlannerTest, StopDuringExecutionStaysOnTheCheckedPath) {
  const Planner planner(model_, world_);
  const PlanResult r = planner.plan(home_, PlanTarget::topGrasp({0.5, 0.3, 0.05}));
  ASSERT_EQ(r.status, PlanStatus::kSuccess) << r.reason;
  for (double f : {0.1, 0.35, 0.6, 0.9}) {
    const Trajectory stopped = r.trajectory.stoppedAt(f * r.trajectory.duration());
    EXPECT_LE(stopped.duration(), r.trajectory.duration() + 1e-9);
    EXPECT_LT(stopped.sample(stopped.duration()).velocity.norm(), 1e-9);
    expectCollisionFree(stopped);
  }
}

TEST_F(PlannerTest, RefusesATargetInsideAnObstacle) {
  const Planner planner(model_, world_);
  const PlanResult r = planner.plan(home_, PlanTarget::topGrasp({0.5, 0.15, 0.1}));
  EXPECT_EQ(r.status, PlanStatus::kGoalInCollision);
  EXPECT_EQ(r.reason, "target (0.500, 0.150, 0.100) m lies inside an obstacle");
  EXPECT_TRUE(r.path.empty());
  EXPECT_TRUE(r.trajectory.empty());
  const PlanResult in_map = planner.plan(home_, PlanTarget::topGrasp({0.29, -0.21, 0.05}));
  EXPECT_EQ(in_map.status, PlanStatus::kGoalInCollision);
  EXPECT_EQ(in_map.reason, "target (0.290, -0.210, 0.050) m lies inside an obstacle");
}

TEST_F(PlannerTest, RefusesATargetWhereTheGripperWouldHitTheTable) {
  const Planner planner(model_, world_);
  const PlanResult r = planner.plan(home_, PlanTarget::topGrasp({0.6, -0.1, 0.004}));
  EXPECT_EQ(r.status, PlanStatus::kGoalInCollision);
  EXPECT_EQ(r.reason.rfind("target (0.600, -0.100, 0.004) m: every arm configuration reaching it "
                           "collides (",
                           0),
            0u)
      << r.reason;
  EXPECT_NE(r.reason.find("touches table"), std::string::npos) << r.reason;
}

TEST_F(PlannerTest, RefusesATargetBeyondReach) {
  const Planner planner(model_, world_);
  const PlanResult r = planner.plan(home_, PlanTarget::topGrasp({0.9, -0.5, 0.3}));
  EXPECT_EQ(r.status, PlanStatus::kGoalOutOfReach);
  EXPECT_EQ(r.reason, "target (0.900, -0.500, 0.300) m is out of reach");
  EXPECT_STREQ(toString(r.status), "target out of reach");
  const PlanResult below = planner.plan(home_, PlanTarget::topGrasp({0.02, 0.12, -0.6}));
  EXPECT_EQ(below.status, PlanStatus::kGoalJointLimits);
  EXPECT_EQ(below.reason,
            "target (0.020, 0.120, -0.600) m is reachable only beyond the joint limits");
}

TEST_F(PlannerTest, RefusesABadStart) {
  const Planner planner(model_, world_);
  JointVector bad = home_;
  bad[1] += 1.0;  // gripper in the table
  PlanResult r = planner.plan(bad, PlanTarget::topGrasp({0.5, 0.0, 0.2}));
  EXPECT_EQ(r.status, PlanStatus::kStartInCollision);
  EXPECT_EQ(r.reason.rfind("start configuration is in collision (", 0), 0u) << r.reason;
  EXPECT_NE(r.reason.find("touches table"), std::string::npos) << r.reason;
  bad = home_;
  bad[2] = 3.0;
  r = planner.plan(bad, PlanTarget::topGrasp({0.5, 0.0, 0.2}));
  EXPECT_EQ(r.status, PlanStatus::kStartOutOfLimits);
  EXPECT_EQ(r.reason, "start: joint3 = 3.000 rad is outside [-2.967, 2.967]");
}

TEST_F(PlannerTest, DirectLineIsUsedWhenFree) {
  const Planner planner(model_, world_);
  const PlanResult r = planner.plan(home_, PlanTarget::topGrasp({0.55, -0.05, 0.25}));
  ASSERT_EQ(r.status, PlanStatus::kSuccess) << r.reason;
  EXPECT_TRUE(r.direct);
  EXPECT_EQ(r.path.size(), 2u);
  expectCollisionFree(r.trajectory);
}

TEST_F(PlannerTest, PlansToAFullPose) {
  const Planner planner(model_, world_);
  // a pose with the gripper tilted 45 degrees, taken from a free configuration
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = (Eigen::AngleAxisd(0.785, Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(3.14159, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  X.translation() = Eigen::Vector3d(0.45, 0.35, 0.25);
  const PlanResult r = planner.plan(home_, PlanTarget::pose(X));
  ASSERT_EQ(r.status, PlanStatus::kSuccess) << r.reason;
  expectCollisionFree(r.trajectory);
  const Eigen::Isometry3d reached =
      model_.toolPose(r.trajectory.sample(r.trajectory.duration()).position);
  EXPECT_TRUE(reached.isApprox(X, 1e-6));
}

TEST_F(PlannerTest, PlannersChosenByNameSolveTheWallProblem) {
  for (const char* name : {"RRT", "BiTRRT", "PRM", "KPIECE1"}) {
    PlannerParams params;
    params.planner = name;
    params.max_collision_checks = 2000000;
    const Planner planner(model_, world_, params);
    const PlanResult r = planner.plan(home_, PlanTarget::topGrasp({0.5, 0.3, 0.05}));
    ASSERT_EQ(r.status, PlanStatus::kSuccess) << name << ": " << r.reason;
    expectCollisionFree(r.trajectory);
  }
}

TEST_F(PlannerTest, CancelAndBudgetStopTheSearch) {
  PlannerParams params;
  params.try_direct_path = false;
  const Planner planner(model_, world_, params);
  PlanResult r = planner.plan(home_, PlanTarget::topGrasp({0.5, 0.3, 0.05}), [] { return true; });
  EXPECT_EQ(r.status, PlanStatus::kNoPathFound);
  EXPECT_EQ(r.reason, "cancelled");
  params.max_collision_checks = 0;
  const Planner starved(model_, world_, params);
  r = starved.plan(home_, PlanTarget::topGrasp({0.5, 0.3, 0.05}));
  EXPECT_EQ(r.status, PlanStatus::kNoPathFound);
  EXPECT_EQ(r.reason,
            "no collision-free path found by RRTConnect within 1.000 s or 0 collision checks");
}

TEST_F(PlannerTest, TimeoutUsesTheGivenClock) {
  ManualClock clock;
  PlannerParams params;
  params.try_direct_path = false;
  params.timeout = 0.5;
  params.max_collision_checks = 100000000;
  const Planner planner(model_, world_, params, &clock);
  int polls = 0;
  // the clock jumps past the deadline on the third poll of the termination condition
  const PlanResult r = planner.plan(home_, PlanTarget::topGrasp({0.5, 0.3, 0.05}), [&] {
    if (++polls == 3) clock.advance(fromSeconds(1.0));
    return false;
  });
  EXPECT_EQ(r.status, PlanStatus::kNoPathFound);
  EXPECT_GE(polls, 3);
}

TEST_F(PlannerTest, RejectsUnknownPlannerNames) {
  PlannerParams params;
  params.planner = "CHOMP";
  try {
    Planner planner(model_, world_, params);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(),
                 "Planner: unknown planner 'CHOMP' (known: RRTConnect, RRT, RRTstar, BiTRRT, PRM, "
                 "KPIECE1, BKPIECE1, LBKPIECE1, EST, SBL)");
  }
}

}  // namespace
}  // namespace laserbt::motion
