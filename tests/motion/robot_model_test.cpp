#include "motion/robot_model.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>

namespace laserbt::motion {
namespace {

constexpr double kPi = 3.14159265358979323846;

std::string referenceUrdf() {
  std::ifstream in(RobotModel::modelsDirectory() + "/assistive_arm.urdf");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string replaceOnce(std::string s, const std::string& from, const std::string& to) {
  const auto pos = s.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  if (pos != std::string::npos) s.replace(pos, from.size(), to);
  return s;
}

JointVector randomConfiguration(const RobotModel& m, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  JointVector q;
  for (int i = 0; i < kArmDof; ++i) {
    q[i] = m.lowerLimits()[i] + unit(rng) * (m.upperLimits()[i] - m.lowerLimits()[i]);
  }
  return q;
}

std::string messageOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "<no exception>";
}

TEST(RobotModel, LoadsJointsLimitsAndAccelerations) {
  const RobotModel m = RobotModel::reference();
  EXPECT_EQ(m.name(), "laserbt_assistive_arm");
  for (int i = 0; i < kArmDof; ++i)
    EXPECT_EQ(m.armJoints()[i].name, "joint" + std::to_string(i + 1));
  EXPECT_DOUBLE_EQ(m.lowerLimits()[1], -2.094);
  EXPECT_DOUBLE_EQ(m.upperLimits()[2], 2.967);
  EXPECT_DOUBLE_EQ(m.maxVelocities()[5], 2.5);
  EXPECT_DOUBLE_EQ(m.maxAccelerations()[0], 3.0);
  EXPECT_DOUBLE_EQ(m.maxAccelerations()[5], 8.0);
  ASSERT_TRUE(m.hasGripper());
  EXPECT_DOUBLE_EQ(m.gripperJoint().upper, 0.04);
  EXPECT_EQ(m.linkNames()[m.toolLink()], "tool");
}

TEST(RobotModel, MissingAccelerationFallsBackToDefault) {
  const std::string urdf = replaceOnce(referenceUrdf(), "acceleration=\"3.0\"", "");
  RobotModelOptions options;
  options.default_acceleration = 1.25;
  const RobotModel m = RobotModel::fromUrdfString(urdf, "", options);
  EXPECT_DOUBLE_EQ(m.maxAccelerations()[0], 1.25);
  EXPECT_DOUBLE_EQ(m.maxAccelerations()[1], 3.0);
}

TEST(RobotModel, FusesCylinderAndSphereCapsIntoCapsules) {
  const RobotModel m = RobotModel::reference();
  // base, link1..4, link5 (sphere), link6, palm, two jaws
  ASSERT_EQ(m.collisionCapsules().size(), 10u);
  int spheres = 0;
  for (const auto& c : m.collisionCapsules()) spheres += (c.a - c.b).norm() < 1e-12;
  EXPECT_EQ(spheres, 1);
  const int link2 = m.linkIndex("link2");
  for (const auto& c : m.collisionCapsules()) {
    if (c.link != link2) continue;
    EXPECT_NEAR(c.a.z(), 0.06, 1e-12);
    EXPECT_NEAR(c.b.z(), 0.42, 1e-12);
    EXPECT_NEAR(c.radius, 0.055, 1e-12);
  }
}

TEST(RobotModel, AllowedCollisionsFromAdjacencyAndSrdf) {
  const RobotModel m = RobotModel::reference();
  auto allowed = [&](const char* a, const char* b) {
    return m.collisionAllowed(m.linkIndex(a), m.linkIndex(b));
  };
  EXPECT_TRUE(allowed("base_link", "link1"));
  EXPECT_TRUE(allowed("link2", "link3"));
  EXPECT_TRUE(allowed("link6", "gripper_base"));  // rigid
  EXPECT_TRUE(allowed("link5", "gripper_base"));  // one movable joint to the rigid group
  EXPECT_TRUE(allowed("link4", "link6"));         // SRDF
  EXPECT_TRUE(allowed("left_jaw", "right_jaw"));  // SRDF
  EXPECT_FALSE(allowed("base_link", "link2"));
  EXPECT_FALSE(allowed("link2", "link4"));
  EXPECT_FALSE(allowed("link1", "left_jaw"));
}

TEST(RobotModel, DetectsSphericalWrist) {
  const RobotModel m = RobotModel::reference();
  const SphericalWristGeometry* g = m.sphericalWrist();
  ASSERT_NE(g, nullptr);
  EXPECT_NEAR(g->shoulder_height, 0.275, 1e-12);
  EXPECT_NEAR(g->upper_arm, 0.48, 1e-12);
  EXPECT_NEAR(g->forearm, 0.45, 1e-12);
  EXPECT_NEAR(g->wrist_to_tool, 0.22, 1e-12);
  EXPECT_NEAR(g->lateral_offset, 0.12, 1e-12);
  const std::string offset =
      replaceOnce(referenceUrdf(), "<origin xyz=\"0 0 0.25\"/><axis xyz=\"0 0 1\"/>",
                  "<origin xyz=\"0.01 0 0.25\"/><axis xyz=\"0 0 1\"/>");
  EXPECT_EQ(RobotModel::fromUrdfString(offset).sphericalWrist(), nullptr);
}

TEST(RobotModel, ForwardKinematicsMatchesHandComputedPoses) {
  const RobotModel m = RobotModel::reference();
  JointVector q = JointVector::Zero();
  Eigen::Isometry3d X = m.toolPose(q);
  // the forearm is offset by 0.12 m along the elbow axis (y at q1 = 0)
  EXPECT_NEAR((X.translation() - Eigen::Vector3d(0, 0.12, 1.425)).norm(), 0.0, 1e-12);
  EXPECT_TRUE(X.linear().isIdentity(1e-12));

  q << kPi / 2, 0, 0, 0, 0, 0;  // the offset turns to -x, the tool turns 90 deg about z
  X = m.toolPose(q);
  EXPECT_NEAR((X.translation() - Eigen::Vector3d(-0.12, 0, 1.425)).norm(), 0.0, 1e-12);
  EXPECT_TRUE(X.linear().col(0).isApprox(Eigen::Vector3d(0, 1, 0), 1e-12));

  q << 0, kPi / 2, 0, 0, 0, 0;  // arm horizontal along +x at shoulder height
  X = m.toolPose(q);
  EXPECT_NEAR((X.translation() - Eigen::Vector3d(1.15, 0.12, 0.275)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((X.linear().col(2) - Eigen::Vector3d(1, 0, 0)).norm(), 0.0, 1e-12);

  q << 0, kPi / 2, -kPi / 2, 0, kPi / 2, 0;  // upper arm along +x, forearm up, tool along +x
  X = m.toolPose(q);
  EXPECT_NEAR((X.translation() - Eigen::Vector3d(0.48 + 0.22, 0.12, 0.275 + 0.45)).norm(), 0.0,
              1e-12);
  EXPECT_NEAR((X.linear().col(2) - Eigen::Vector3d(1, 0, 0)).norm(), 0.0, 1e-12);

  q << kPi / 2, kPi / 2, 0, 0, 0, 0;  // arm horizontal along +y
  X = m.toolPose(q);
  EXPECT_NEAR((X.translation() - Eigen::Vector3d(-0.12, 1.15, 0.275)).norm(), 0.0, 1e-12);
}

TEST(RobotModel, LinkPosesAgreeWithToolPoseAndGripperOpening) {
  const RobotModel m = RobotModel::reference();
  std::mt19937_64 rng(7);
  std::vector<Eigen::Isometry3d> poses;
  for (int k = 0; k < 20; ++k) {
    const JointVector q = randomConfiguration(m, rng);
    m.linkPoses(q, 0.03, poses);
    EXPECT_TRUE(poses[m.toolLink()].isApprox(m.toolPose(q), 1e-12));
    const Eigen::Vector3d gap = poses[m.linkIndex("left_jaw")].translation() -
                                poses[m.linkIndex("right_jaw")].translation();
    EXPECT_NEAR(gap.norm(), 0.06, 1e-12);  // jaws open symmetrically by 2 q
  }
}

TEST(RobotModel, JacobianMatchesFiniteDifferences) {
  const RobotModel m = RobotModel::reference();
  std::mt19937_64 rng(42);
  const double h = 1e-6;
  for (int k = 0; k < 100; ++k) {
    const JointVector q = randomConfiguration(m, rng);
    const Jacobian J = m.jacobian(q);
    const Eigen::Isometry3d X = m.toolPose(q);
    for (int i = 0; i < kArmDof; ++i) {
      JointVector qp = q;
      qp[i] += h;
      const Eigen::Isometry3d Xp = m.toolPose(qp);
      const Eigen::Vector3d v = (Xp.translation() - X.translation()) / h;
      const Eigen::AngleAxisd aa(Xp.linear() * X.linear().transpose());
      const Eigen::Vector3d w = aa.angle() * aa.axis() / h;
      EXPECT_NEAR((J.block<3, 1>(0, i) - v).norm(), 0.0, 1e-5) << "joint " << i;
      EXPECT_NEAR((J.block<3, 1>(3, i) - w).norm(), 0.0, 1e-5) << "joint " << i;
    }
  }
}

TEST(RobotModel, PointJacobianMatchesFiniteDifferences) {
  const RobotModel m = RobotModel::reference();
  std::mt19937_64 rng(3);
  std::vector<Eigen::Isometry3d> poses, poses_p;
  const int link = m.linkIndex("link3");
  const Eigen::Vector3d p_Link(0.02, -0.01, 0.2);
  const double h = 1e-6;
  for (int k = 0; k < 20; ++k) {
    const JointVector q = randomConfiguration(m, rng);
    m.linkPoses(q, 0.0, poses);
    const Eigen::Vector3d p = poses[link] * p_Link;
    const auto Jp = m.pointJacobian(q, link, p);
    for (int i = 0; i < kArmDof; ++i) {
      JointVector qp = q;
      qp[i] += h;
      m.linkPoses(qp, 0.0, poses_p);
      EXPECT_NEAR((Jp.col(i) - (poses_p[link] * p_Link - p) / h).norm(), 0.0, 1e-5);
    }
  }
}

TEST(RobotModel, JointReachBoundsSurfaceMotion) {
  const RobotModel m = RobotModel::reference();
  std::mt19937_64 rng(11);
  std::normal_distribution<double> noise(0.0, 0.02);
  std::vector<Eigen::Isometry3d> a, b;
  for (int k = 0; k < 200; ++k) {
    const JointVector q = randomConfiguration(m, rng);
    JointVector dq;
    for (int i = 0; i < kArmDof; ++i) dq[i] = noise(rng);
    m.linkPoses(q, 0.04, a);
    m.linkPoses(q + dq, 0.04, b);
    const double bound = m.jointReach().dot(dq.cwiseAbs());
    for (const auto& c : m.collisionCapsules()) {
      for (const Eigen::Vector3d& p : {c.a, c.b}) {
        // a surface point of the capsule: the end point pushed out by the radius
        const Eigen::Vector3d s = p + Eigen::Vector3d(c.radius, 0, 0);
        EXPECT_LE((b[c.link] * s - a[c.link] * s).norm(), bound + 1e-12);
      }
    }
  }
}

TEST(RobotModel, RejectsBoxCollisionShapesOnTheRobot) {
  const std::string urdf =
      replaceOnce(referenceUrdf(), "<origin xyz=\"0 0 0.0\"/><geometry><sphere radius=\"0.045\"/>",
                  "<origin xyz=\"0 0 0.0\"/><geometry><box size=\"0.1 0.1 0.1\"/>");
  EXPECT_EQ(messageOf([&] { RobotModel::fromUrdfString(urdf, "", {}, "arm.urdf"); }),
            "arm.urdf: link 'link5': box collision shapes are not supported on the robot (use "
            "capsules: cylinder + sphere caps, or spheres)");
}

TEST(RobotModel, RejectsWrongJointCount) {
  std::string urdf = replaceOnce(referenceUrdf(), "<joint name=\"joint6\" type=\"revolute\">",
                                 "<joint name=\"joint6\" type=\"fixed\">");
  EXPECT_EQ(messageOf([&] { RobotModel::fromUrdfString(urdf, "", {}, "arm.urdf"); }),
            "arm.urdf: expected 6 revolute joints between the root and 'tool', found 5");
}

TEST(RobotModel, ReportsUnreadableFilesAndUnknownSrdfLinks) {
  EXPECT_EQ(messageOf([] { RobotModel::fromUrdfFile("/nonexistent/arm.urdf"); }),
            "cannot read URDF file '/nonexistent/arm.urdf'");
  const std::string srdf =
      "<robot name=\"x\"><disable_collisions link1=\"link4\" link2=\"elbow\"/></robot>";
  EXPECT_EQ(messageOf([&] { RobotModel::fromUrdfString(referenceUrdf(), srdf, {}, "arm.urdf"); }),
            "arm.urdf (SRDF): <disable_collisions> names unknown link 'elbow'");
  EXPECT_EQ(messageOf([] { RobotModel::fromUrdfString("<robot", "", {}, "bad.urdf"); }),
            "bad.urdf: urdfdom could not parse the URDF");
}

TEST(RobotModel, RejectsNonPositiveAcceleration) {
  const std::string urdf =
      replaceOnce(referenceUrdf(), "acceleration=\"3.0\"", "acceleration=\"-1\"");
  const std::string msg = messageOf([&] { RobotModel::fromUrdfString(urdf, "", {}, "arm.urdf"); });
  EXPECT_NE(msg.find("joint 'joint1': acceleration must be > 0, got -1"), std::string::npos) << msg;
}

}  // namespace
}  // namespace laserbt::motion
