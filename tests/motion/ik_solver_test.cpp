#include "motion/ik_solver.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>
#include <sstream>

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

double poseError(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  const Eigen::AngleAxisd aa(a.linear() * b.linear().transpose());
  return (a.translation() - b.translation()).norm() + std::abs(aa.angle());
}

JointVector homeConfiguration() {
  JointVector q;
  q << 0.0, 0.3, 1.6, 0.0, 1.2, 0.0;
  return q;
}

TEST(IkSolver, FullPoseRoundTripsOnThousandRandomReachablePoses) {
  const RobotModel m = RobotModel::reference();
  const IkSolver ik(m);
  std::mt19937_64 rng(20240613);
  std::vector<JointVector> solutions;
  int found_original = 0;
  for (int k = 0; k < 1000; ++k) {
    const JointVector q = randomConfiguration(m, rng);
    const Eigen::Isometry3d X = m.toolPose(q);
    const IkStatus status = ik.solve(X, homeConfiguration(), solutions);
    ASSERT_EQ(status, IkStatus::kSuccess) << "pose " << k << " q " << q.transpose();
    for (const auto& s : solutions) {
      EXPECT_LT(poseError(m.toolPose(s), X), 2e-6);
      EXPECT_TRUE(m.withinLimits(s));
    }
    for (const auto& s : solutions) {
      if ((s - q).norm() < 1e-4) {
        ++found_original;
        break;
      }
    }
  }
  // Every branch is enumerated, so the configuration the pose came from is among them (except
  // on the wrist singularity, where q4 and q6 trade off).
  EXPECT_GE(found_original, 995);
}

TEST(IkSolver, TopGraspRoundTripsOverTheWorkspace) {
  const RobotModel m = RobotModel::reference();
  const IkSolver ik(m);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> x(0.15, 0.75), y(-0.35, 0.35), z(0.02, 0.4);
  std::vector<JointVector> solutions;
  const JointVector seed = homeConfiguration();
  for (int k = 0; k < 1000; ++k) {
    const Eigen::Vector3d p(x(rng), y(rng), z(rng));
    ASSERT_EQ(ik.solveTopGrasp(p, seed, solutions), IkStatus::kSuccess) << p.transpose();
    for (const auto& s : solutions) {
      const Eigen::Isometry3d X = m.toolPose(s);
      EXPECT_LT((X.translation() - p).norm(), 2e-6);
      EXPECT_LT((X.linear().col(2) - Eigen::Vector3d(0, 0, -1)).norm(), 2e-6);
    }
    // the first solution keeps the seed's q6 (yaw is free)
    EXPECT_NEAR(solutions.front()[5], seed[5], 1e-9);
  }
}

TEST(IkSolver, TopGraspReachesTheFarCornersTwoCentimetresAboveTheTable) {
  const RobotModel m = RobotModel::reference();
  const IkSolver ik(m);
  std::vector<JointVector> solutions;
  for (const Eigen::Vector3d& p :
       {Eigen::Vector3d(0.75, 0.35, 0.02), Eigen::Vector3d(0.75, -0.35, 0.02),
        Eigen::Vector3d(0.15, 0.35, 0.02), Eigen::Vector3d(0.15, 0.0, 0.4)}) {
    EXPECT_EQ(ik.solveTopGrasp(p, homeConfiguration(), solutions), IkStatus::kSuccess)
        << p.transpose();
  }
}

TEST(IkSolver, SaysWhyItFailed) {
  const RobotModel m = RobotModel::reference();
  const IkSolver ik(m);
  std::vector<JointVector> solutions;
  EXPECT_EQ(ik.solveTopGrasp({1.4, 0.0, 0.3}, homeConfiguration(), solutions),
            IkStatus::kOutOfReach);
  EXPECT_TRUE(solutions.empty());
  // 0.6 m below the base: geometrically reachable, but the shoulder would have to turn
  // beyond its 120 degree limit
  EXPECT_EQ(ik.solveTopGrasp({0.02, 0.12, -0.6}, homeConfiguration(), solutions),
            IkStatus::kJointLimits);
  const auto reject_all = [](const JointVector&) { return false; };
  EXPECT_EQ(ik.solveTopGrasp({0.5, 0.0, 0.2}, homeConfiguration(), solutions, reject_all),
            IkStatus::kCollision);
  EXPECT_STREQ(toString(IkStatus::kOutOfReach), "out of reach");
  EXPECT_STREQ(toString(IkStatus::kJointLimits), "outside the joint limits");
  EXPECT_STREQ(toString(IkStatus::kCollision), "in collision");
}

TEST(IkSolver, FilterSelectsAmongSolutions) {
  const RobotModel m = RobotModel::reference();
  const IkSolver ik(m);
  std::vector<JointVector> all, filtered;
  const Eigen::Vector3d p(0.5, 0.1, 0.2);
  ASSERT_EQ(ik.solveTopGrasp(p, homeConfiguration(), all), IkStatus::kSuccess);
  ASSERT_GT(all.size(), 1u);
  const auto elbow_negative = [](const JointVector& q) { return q[2] < 0.0; };
  ASSERT_EQ(ik.solveTopGrasp(p, homeConfiguration(), filtered, elbow_negative), IkStatus::kSuccess);
  for (const auto& q : filtered) EXPECT_LT(q[2], 0.0);
  EXPECT_LT(filtered.size(), all.size());
}

TEST(IkSolver, NumericFallbackSolvesArmsWithoutClosedForm) {
  std::ifstream in(RobotModel::modelsDirectory() + "/assistive_arm.urdf");
  std::stringstream ss;
  ss << in.rdbuf();
  std::string urdf = ss.str();
  const std::string from = "<origin xyz=\"0 0 0.25\"/><axis xyz=\"0 0 1\"/>";
  urdf.replace(urdf.find(from), from.size(), "<origin xyz=\"0.02 0 0.25\"/><axis xyz=\"0 0 1\"/>");
  const RobotModel m = RobotModel::fromUrdfString(urdf);
  ASSERT_EQ(m.sphericalWrist(), nullptr);
  const IkSolver ik(m);
  std::mt19937_64 rng(99);
  std::normal_distribution<double> noise(0.0, 0.3);
  std::vector<JointVector> solutions;
  int solved = 0, solved_top = 0;
  constexpr int kTrials = 100;
  for (int k = 0; k < kTrials; ++k) {
    const JointVector q = randomConfiguration(m, rng);
    JointVector seed = q;
    for (int i = 0; i < kArmDof; ++i) seed[i] += noise(rng);
    const Eigen::Isometry3d X = m.toolPose(q);
    if (ik.solve(X, seed, solutions, {}, &rng) == IkStatus::kSuccess) {
      ++solved;
      EXPECT_LT(poseError(m.toolPose(solutions.front()), X), 2e-6);
    }
  }
  std::uniform_real_distribution<double> x(0.2, 0.7), y(-0.3, 0.3), z(0.05, 0.35);
  for (int k = 0; k < kTrials; ++k) {
    const Eigen::Vector3d p(x(rng), y(rng), z(rng));
    if (ik.solveTopGrasp(p, homeConfiguration(), solutions, {}, &rng) == IkStatus::kSuccess) {
      ++solved_top;
      const Eigen::Isometry3d X = m.toolPose(solutions.front());
      EXPECT_LT((X.translation() - p).norm(), 2e-6);
      EXPECT_LT((X.linear().col(2) + Eigen::Vector3d::UnitZ()).norm(), 2e-6);
    }
  }
  EXPECT_GE(solved, 97);
  EXPECT_GE(solved_top, 97);
}

TEST(IkSolver, TopGraspRotationPointsDown) {
  const Eigen::Matrix3d R = topGraspRotation(0.7);
  EXPECT_NEAR(R.determinant(), 1.0, 1e-12);
  EXPECT_TRUE(R.col(2).isApprox(Eigen::Vector3d(0, 0, -1)));
  EXPECT_NEAR(std::atan2(R(1, 0), R(0, 0)), 0.7, 1e-12);
}

}  // namespace
}  // namespace laserbt::motion
