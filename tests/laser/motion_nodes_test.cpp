// Tests of the arm motion nodes (PlanAndGo, GoToPose, TwistJog, Yaw, Grip, StopArm,
// TargetReachable) on the simulated reference arm of TestRobotContext.

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <string>

#include "bt_nodes/laser/laser_nodes.h"
#include "bt_nodes/xml_loader.h"
#include "motion/reference_scene.h"
#include "tests/laser/test_robot_context.h"

namespace laserbt::laser {
namespace {

using bt::NodeStatus;
using testing::TestRobotContext;
using testing::TestRobotContextParams;
using namespace std::chrono_literals;

std::string treeXml(const std::string& body) {
  return R"(<root BTCPP_format="4"><BehaviorTree ID="Main">)" + body + "</BehaviorTree></root>";
}

class Harness {
 public:
  explicit Harness(TestRobotContextParams params = {}) : ctx(std::move(params)) {
    bt::registerBuiltinNodes(registry);
    registerMotionNodes(registry, &ctx);
  }

  bt::Tree build(const std::string& body) {
    return bt::XmlLoader(registry).buildFromText(treeXml(body), ctx.clock());
  }

  /// Ticks every `period` (advancing the simulation between ticks) until the tree is no
  /// longer RUNNING or `max_s` simulated seconds passed; `took` gets the time used [s].
  NodeStatus run(bt::Tree& tree, double max_s, double* took = nullptr, Duration period = 20ms) {
    const Timestamp start = ctx.clock().now();
    NodeStatus s = tree.tickOnce();
    while (s == NodeStatus::Running && ctx.clock().now() - start < fromSeconds(max_s)) {
      ctx.advance(period);
      s = tree.tickOnce();
    }
    if (took) *took = toSeconds(ctx.clock().now() - start);
    return s;
  }

  double maxJointSpeed() { return ctx.jointVelocities().cwiseAbs().maxCoeff(); }

  TestRobotContext ctx;
  bt::NodeRegistry registry;
};

std::string blackboardText(bt::Tree& tree, const std::string& key) {
  return tree.blackboard().get<std::string>(key).value_or("<unset>");
}

// ---- PlanAndGo ----------------------------------------------------------------------------

TEST(PlanAndGoTest, ReachesATopGraspTargetInTheWorkspace) {
  Harness h;
  bt::Tree tree = h.build(R"(<PlanAndGo target="0.55;0.15;0.08" error="{err}"/>)");
  double took = 0.0;
  ASSERT_EQ(h.run(tree, 20.0, &took), NodeStatus::Success);
  const Eigen::Isometry3d X = h.ctx.toolPose();
  EXPECT_LT((X.translation() - Eigen::Vector3d(0.55, 0.15, 0.08)).norm(), 0.02);
  EXPECT_LT(X.linear().col(2).z(), -0.99) << "the tool should point down";
  EXPECT_LT(h.maxJointSpeed(), 1e-2);
  EXPECT_GT(took, 0.3);
  EXPECT_EQ(blackboardText(tree, "err"), "");
  const auto announced = h.ctx.announcedTargets();
  ASSERT_EQ(announced.size(), 2u);
  ASSERT_TRUE(announced[0].has_value());
  EXPECT_TRUE(announced[0]->isApprox(Eigen::Vector3d(0.55, 0.15, 0.08)));
  EXPECT_FALSE(announced[1].has_value());
  EXPECT_TRUE(h.ctx.failures().empty());
}

TEST(PlanAndGoTest, RefusesAnUnreachableTargetWithAReport) {
  Harness h;
  const motion::JointVector q0 = h.ctx.jointPositions();
  bt::Tree tree = h.build(R"(<PlanAndGo name="reach" target="1.6;0;0.1" error="{err}"/>)");
  EXPECT_EQ(tree.tickOnce(), NodeStatus::Failure);
  const auto failures = h.ctx.failures();
  ASSERT_EQ(failures.size(), 1u);
  EXPECT_EQ(failures[0].kind, "planning");
  EXPECT_NE(failures[0].node.find("reach"), std::string::npos) << failures[0].node;
  EXPECT_NE(failures[0].message.find("no motion to (1.600, 0.000, 0.100) m"), std::string::npos)
      << failures[0].message;
  EXPECT_NE(failures[0].message.find("out of reach"), std::string::npos) << failures[0].message;
  EXPECT_NE(blackboardText(tree, "err").find("target out of reach"), std::string::npos)
      << blackboardText(tree, "err");
  h.ctx.advance(200ms);
  EXPECT_LT((h.ctx.jointPositions() - q0).norm(), 1e-9) << "nothing may move";
  EXPECT_TRUE(h.ctx.announcedTargets().empty());
}

TEST(PlanAndGoTest, RefusesATargetInsideTheTable) {
  Harness h;
  bt::Tree tree = h.build(R"(<PlanAndGo target="0.4;0.1;-0.02"/>)");
  EXPECT_EQ(tree.tickOnce(), NodeStatus::Failure);
  ASSERT_EQ(h.ctx.failures().size(), 1u);
  EXPECT_NE(h.ctx.failures()[0].message.find("inside an obstacle"), std::string::npos)
      << h.ctx.failures()[0].message;
}

TEST(PlanAndGoTest, HaltMidMotionStopsTheArm) {
  Harness h;
  const Eigen::Vector3d target(0.6, -0.2, 0.1);
  bt::Tree tree = h.build(R"(<PlanAndGo target="0.6;-0.2;0.1"/>)");
  ASSERT_EQ(tree.tickOnce(), NodeStatus::Running);
  for (int i = 0; i < 12; ++i) {
    h.ctx.advance(20ms);
    ASSERT_EQ(tree.tickOnce(), NodeStatus::Running);
  }
  EXPECT_GT(h.maxJointSpeed(), 0.05) << "the arm should be moving before the halt";
  tree.haltTree();
  h.ctx.advance(1500ms);
  EXPECT_LT(h.maxJointSpeed(), 1e-3);
  const Eigen::Vector3d p = h.ctx.toolPose().translation();
  h.ctx.advance(500ms);
  EXPECT_LT((h.ctx.toolPose().translation() - p).norm(), 1e-4) << "the arm must stay stopped";
  EXPECT_GT((p - target).norm(), 0.03) << "halted before the end";
  const auto announced = h.ctx.announcedTargets();
  ASSERT_FALSE(announced.empty());
  EXPECT_FALSE(announced.back().has_value());
}

TEST(PlanAndGoTest, AddsTheOffsetToTheTarget) {
  Harness h;
  bt::Tree tree = h.build(R"(<PlanAndGo target="0.5;-0.1;0.05" offset="0;0;0.1"/>)");
  ASSERT_EQ(h.run(tree, 20.0), NodeStatus::Success);
  EXPECT_LT((h.ctx.toolPose().translation() - Eigen::Vector3d(0.5, -0.1, 0.15)).norm(), 0.02);
}

TEST(PlanAndGoTest, SpeedScalesMakeTheMotionSlower) {
  const std::string full = R"(<PlanAndGo target="0.55;0.2;0.1"/>)";
  double t_full = 0.0, t_port = 0.0, t_context = 0.0;
  {
    Harness h;
    bt::Tree tree = h.build(full);
    ASSERT_EQ(h.run(tree, 30.0, &t_full), NodeStatus::Success);
  }
  {
    Harness h;
    bt::Tree tree = h.build(R"(<PlanAndGo target="0.55;0.2;0.1" speed_scale="0.4"/>)");
    ASSERT_EQ(h.run(tree, 30.0, &t_port), NodeStatus::Success);
    EXPECT_LT((h.ctx.toolPose().translation() - Eigen::Vector3d(0.55, 0.2, 0.1)).norm(), 0.02);
  }
  {
    Harness h;
    h.ctx.setSpeedScale(0.4);
    bt::Tree tree = h.build(full);
    ASSERT_EQ(h.run(tree, 30.0, &t_context), NodeStatus::Success);
  }
  ::testing::Test::RecordProperty("seconds_full", std::to_string(t_full));
  ::testing::Test::RecordProperty("seconds_port_0_4", std::to_string(t_port));
  ::testing::Test::RecordProperty("seconds_context_0_4", std::to_string(t_context));
  EXPECT_GT(t_port, 2.0 * t_full) << t_full << " s at full speed";
  EXPECT_GT(t_context, 2.0 * t_full) << t_full << " s at full speed";
}

TEST(PlanAndGoTest, KeepsTheCurrentOrientationWhenAsked) {
  // Start with the tool tilted: the home pose with a bent wrist.
  motion::JointVector q = motion::referenceHomeConfiguration(motion::RobotModel::reference());
  q[4] += 0.3;
  TestRobotContextParams params;
  params.initial_position.assign(q.data(), q.data() + q.size());
  Harness h(params);
  const Eigen::Matrix3d R0 = h.ctx.toolPose().linear();
  ASSERT_GT(R0.col(2).z(), -0.99) << "the start should not be a top grasp";
  bt::Tree tree = h.build(R"(<PlanAndGo target="0.45;0.1;0.2" orientation="current"/>)");
  ASSERT_EQ(h.run(tree, 20.0), NodeStatus::Success);
  const Eigen::Isometry3d X = h.ctx.toolPose();
  EXPECT_LT((X.translation() - Eigen::Vector3d(0.45, 0.1, 0.2)).norm(), 0.02);
  EXPECT_LT(Eigen::AngleAxisd(R0.transpose() * X.linear()).angle(), 0.03);
}

TEST(PlanAndGoTest, FailsOnAnArmFault) {
  Harness h;
  bt::Tree tree = h.build(R"(<PlanAndGo target="0.6;0.2;0.1" error="{err}"/>)");
  ASSERT_EQ(tree.tickOnce(), NodeStatus::Running);
  h.ctx.advance(200ms);
  h.ctx.simArm().injectFault(drivers::FaultCode::kCollision, "bumped into something");
  EXPECT_EQ(tree.tickOnce(), NodeStatus::Failure);
  const auto failures = h.ctx.failures();
  ASSERT_EQ(failures.size(), 1u);
  EXPECT_EQ(failures[0].kind, "arm");
  EXPECT_NE(failures[0].message.find("collision"), std::string::npos) << failures[0].message;
  EXPECT_NE(failures[0].message.find("bumped into something"), std::string::npos);
  EXPECT_NE(blackboardText(tree, "err").find("bumped"), std::string::npos);
  EXPECT_FALSE(h.ctx.announcedTargets().back().has_value());
}

TEST(PlanAndGoTest, FailsWhenTheFaultedArmRefusesTheMotion) {
  Harness h;
  h.ctx.simArm().setEmergencyStop(true);
  bt::Tree tree = h.build(R"(<PlanAndGo target="0.5;0.1;0.1" error="{err}"/>)");
  EXPECT_EQ(tree.tickOnce(), NodeStatus::Failure);
  const auto failures = h.ctx.failures();
  ASSERT_EQ(failures.size(), 1u);
  EXPECT_EQ(failures[0].kind, "arm");
  EXPECT_EQ(failures[0].node, "Main/PlanAndGo");
  EXPECT_NE(failures[0].message.find("the arm refused the trajectory (rejected_fault)"),
            std::string::npos)
      << failures[0].message;
  EXPECT_NE(blackboardText(tree, "err").find("rejected_fault"), std::string::npos);
  EXPECT_TRUE(h.ctx.announcedTargets().empty());
}

TEST(PlanAndGoTest, DropsAJogInForce) {
  Harness h;
  motion::TwistCommand jog;
  jog.linear = Eigen::Vector3d(0.0, 0.025, 0.0);
  h.ctx.commandTwist(jog);
  h.ctx.advance(50ms);
  bt::Tree tree = h.build(R"(<PlanAndGo target="0.5;0.0;0.15"/>)");
  ASSERT_EQ(h.run(tree, 20.0), NodeStatus::Success);
  EXPECT_FALSE(h.ctx.commandActive());
  EXPECT_LT((h.ctx.toolPose().translation() - Eigen::Vector3d(0.5, 0.0, 0.15)).norm(), 0.02);
}

motion::CollisionBox wall() {
  motion::CollisionBox box;
  box.name = "wall";
  box.X_BaseBox.translation() = Eigen::Vector3d(0.55, 0.0, 0.15);
  box.size = Eigen::Vector3d(0.04, 0.5, 0.3);
  return box;
}

TEST(PlanAndGoTest, PlansAroundAnObstacle) {
  // Two queries: OMPL's process-wide random stream differs between them (it is seeded once per
  // process), and both must find a collision-free way.
  for (int run = 0; run < 2; ++run) {
    Harness h;
    h.ctx.addObstacle(wall());
    const auto world = h.ctx.makeCollisionWorld();
    bt::Tree tree = h.build(R"(<PlanAndGo target="0.68;0.05;0.1"/>)");
    NodeStatus s = tree.tickOnce();
    bool collided = false;
    for (int i = 0; i < 1000 && s == NodeStatus::Running; ++i) {
      h.ctx.advance(20ms);
      collided = collided || world->inCollision(h.ctx.jointPositions());
      s = tree.tickOnce();
    }
    ASSERT_EQ(s, NodeStatus::Success)
        << (h.ctx.failures().empty() ? std::string("") : h.ctx.failures()[0].message);
    EXPECT_FALSE(collided) << "the executed motion touched the wall";
    EXPECT_LT((h.ctx.toolPose().translation() - Eigen::Vector3d(0.68, 0.05, 0.1)).norm(), 0.02);
  }
}

// ---- GoToPose -----------------------------------------------------------------------------

TEST(GoToPoseTest, ReturnsHome) {
  const motion::JointVector home =
      motion::referenceHomeConfiguration(motion::RobotModel::reference());
  motion::JointVector q = home;
  q[0] += 0.5;
  q[1] -= 0.2;
  TestRobotContextParams params;
  params.initial_position.assign(q.data(), q.data() + q.size());
  Harness h(params);
  bt::Tree tree = h.build(R"(<GoToPose pose="home"/>)");
  ASSERT_EQ(h.run(tree, 20.0), NodeStatus::Success);
  EXPECT_LT((h.ctx.jointPositions() - home).cwiseAbs().maxCoeff(), 0.01);
  EXPECT_TRUE(h.ctx.failures().empty());
}

TEST(GoToPoseTest, SucceedsAtOnceWhenAlreadyThere) {
  Harness h;
  bt::Tree tree = h.build(R"(<GoToPose/>)");
  EXPECT_EQ(tree.tickOnce(), NodeStatus::Success);
  EXPECT_TRUE(h.ctx.failures().empty()) << h.ctx.failures()[0].message;
  EXPECT_TRUE(h.ctx.announcedTargets().empty());
}

TEST(GoToPoseTest, UnknownNameListsTheKnownPoses) {
  Harness h;
  h.ctx.setNamedPose("rest", h.ctx.jointPositions());
  bt::Tree tree = h.build(R"(<GoToPose pose="nowhere"/>)");
  try {
    tree.tickOnce();
    FAIL() << "expected a NodeError";
  } catch (const bt::NodeError& e) {
    EXPECT_NE(std::string(e.what()).find("unknown pose 'nowhere'; known poses: home, rest"),
              std::string::npos)
        << e.what();
  }
}

// ---- TwistJog -----------------------------------------------------------------------------

TEST(TwistJogTest, RefreshesTheCommandEveryTickAndClearsItOnHalt) {
  Harness h;
  const Eigen::Vector3d p0 = h.ctx.toolPose().translation();
  bt::Tree tree = h.build(R"(<TwistJog linear="0.025;0;0"/>)");
  for (int i = 0; i < 20; ++i) {
    ASSERT_EQ(tree.tickOnce(), NodeStatus::Running);
    EXPECT_EQ(h.ctx.twistCount(), i + 1);
    ASSERT_TRUE(h.ctx.lastTwist());
    EXPECT_EQ(h.ctx.lastTwist()->stamp, h.ctx.clock().now());
    EXPECT_TRUE(h.ctx.commandActive());
    h.ctx.advance(50ms);
  }
  const auto twist = *h.ctx.lastTwist();
  EXPECT_TRUE(twist.linear.isApprox(Eigen::Vector3d(0.025, 0.0, 0.0)));
  EXPECT_EQ(twist.linear_frame, motion::TwistFrame::kBase);
  const Eigen::Vector3d moved = h.ctx.toolPose().translation() - p0;
  EXPECT_NEAR(moved.x(), 0.025 * 1.0, 0.006) << "1 s of jogging at 0.025 m/s";
  EXPECT_LT(std::hypot(moved.y(), moved.z()), 0.002);
  tree.haltTree();
  EXPECT_FALSE(h.ctx.commandActive()) << "halt must clear the command at once";
  h.ctx.advance(500ms);
  EXPECT_LT(h.maxJointSpeed(), 1e-3);
}

TEST(TwistJogTest, DurationModeSucceedsAndClears) {
  Harness h;
  bt::Tree tree = h.build(R"(<TwistJog linear="0;0;0.025" duration="0.3"/>)");
  double took = 0.0;
  ASSERT_EQ(h.run(tree, 2.0, &took), NodeStatus::Success);
  EXPECT_NEAR(took, 0.3, 0.021);
  EXPECT_FALSE(h.ctx.commandActive());
  h.ctx.advance(500ms);
  EXPECT_LT(h.maxJointSpeed(), 1e-3);
}

TEST(TwistJogTest, ToolFrameMovesAlongTheToolAxes) {
  Harness h;
  const Eigen::Vector3d p0 = h.ctx.toolPose().translation();
  // At home the tool points down: tool +z is base -z.
  bt::Tree tree = h.build(R"(<TwistJog linear="0;0;0.025" frame="tool" duration="1"/>)");
  ASSERT_EQ(h.run(tree, 3.0), NodeStatus::Success);
  EXPECT_EQ(h.ctx.lastTwist()->linear_frame, motion::TwistFrame::kTool);
  EXPECT_EQ(h.ctx.lastTwist()->angular_frame, motion::TwistFrame::kTool);
  EXPECT_LT(h.ctx.toolPose().translation().z() - p0.z(), -0.015);
}

TEST(TwistJogTest, FailsOnAnArmFault) {
  Harness h;
  bt::Tree tree = h.build(R"(<TwistJog linear="0.025;0;0"/>)");
  ASSERT_EQ(tree.tickOnce(), NodeStatus::Running);
  h.ctx.advance(100ms);
  h.ctx.simArm().injectFault(drivers::FaultCode::kOverload, "joint 2 overloaded");
  EXPECT_EQ(tree.tickOnce(), NodeStatus::Failure);
  EXPECT_FALSE(h.ctx.commandActive());
  ASSERT_EQ(h.ctx.failures().size(), 1u);
  EXPECT_NE(h.ctx.failures()[0].message.find("joint 2 overloaded"), std::string::npos);
}

// ---- Yaw ----------------------------------------------------------------------------------

double turnedAboutToolZ(const Eigen::Isometry3d& X0, const Eigen::Isometry3d& X1) {
  const Eigen::AngleAxisd d(X0.linear().transpose() * X1.linear());
  return d.angle() * d.axis().z();
}

TEST(YawTest, RotatesTheToolAboutItsZByTheAngleAndStops) {
  for (const double rate : {0.25, -0.25}) {
    Harness h;
    const Eigen::Isometry3d X0 = h.ctx.toolPose();
    bt::Tree tree = h.build(R"(<Yaw angle="1.0" rate=")" + std::to_string(rate) + R"("/>)");
    double took = 0.0;
    ASSERT_EQ(h.run(tree, 10.0, &took), NodeStatus::Success) << "rate " << rate;
    EXPECT_GT(took, 3.5) << "1 rad at 0.25 rad/s";
    EXPECT_FALSE(h.ctx.commandActive());
    h.ctx.advance(500ms);
    EXPECT_LT(h.maxJointSpeed(), 1e-3);
    const Eigen::Isometry3d X1 = h.ctx.toolPose();
    const double turned = turnedAboutToolZ(X0, X1);
    EXPECT_NEAR(turned, rate > 0 ? 1.0 : -1.0, 3.0 * M_PI / 180.0) << "rate " << rate;
    EXPECT_LT((X1.translation() - X0.translation()).norm(), 0.01);
    EXPECT_LT(X1.linear().col(2).z(), -0.99) << "still pointing down";
  }
}

TEST(YawTest, WithoutAngleRotatesUntilHalted) {
  Harness h;
  const Eigen::Isometry3d X0 = h.ctx.toolPose();
  bt::Tree tree = h.build(R"(<Yaw/>)");
  for (int i = 0; i < 100; ++i) {
    ASSERT_EQ(tree.tickOnce(), NodeStatus::Running);
    h.ctx.advance(20ms);
  }
  const auto twist = *h.ctx.lastTwist();
  EXPECT_DOUBLE_EQ(twist.angular.z(), 0.25);
  EXPECT_EQ(twist.angular_frame, motion::TwistFrame::kTool);
  tree.haltTree();
  EXPECT_FALSE(h.ctx.commandActive());
  h.ctx.advance(500ms);
  EXPECT_LT(h.maxJointSpeed(), 1e-3);
  EXPECT_NEAR(turnedAboutToolZ(X0, h.ctx.toolPose()), 0.5, 0.06) << "2 s at 0.25 rad/s";
}

TEST(YawTest, ReportsAStallAtTheWristLimit) {
  // The reference wrist turns +-2.967 rad: a full turn in one go is beyond it.
  Harness h;
  bt::Tree tree = h.build(R"(<Yaw name="unscrew" angle="6.283" rate="-0.5"/>)");
  ASSERT_EQ(h.run(tree, 30.0), NodeStatus::Failure);
  EXPECT_FALSE(h.ctx.commandActive());
  const auto failures = h.ctx.failures();
  ASSERT_EQ(failures.size(), 1u);
  EXPECT_EQ(failures[0].kind, "arm");
  EXPECT_NE(failures[0].message.find("yaw stalled after"), std::string::npos)
      << failures[0].message;
  EXPECT_NE(failures[0].message.find("of 6.283 rad"), std::string::npos) << failures[0].message;
  h.ctx.advance(500ms);
  EXPECT_LT(h.maxJointSpeed(), 1e-3);
}

// ---- Grip ---------------------------------------------------------------------------------

drivers::sim::world::WorldObject blockAt(const Eigen::Vector3d& p_Base) {
  drivers::sim::world::WorldObject o;
  o.name = "block";
  o.X_BaseObject.translation() = p_Base;
  drivers::sim::world::ObjectPart part;
  part.shape = drivers::sim::world::PartShape::kCylinder;  // upright: 3 cm wide at any yaw
  part.dims = Eigen::Vector3d(0.015, 0.04, 0.0);
  o.parts.push_back(part);
  return o;
}

TEST(GripTest, ClosesOnAnObjectAndHoldsItThenOpens) {
  const motion::RobotModel model = motion::RobotModel::reference();
  const Eigen::Vector3d tool =
      model.toolPose(motion::referenceHomeConfiguration(model)).translation();
  TestRobotContextParams params;
  params.objects.push_back(blockAt(tool + Eigen::Vector3d(0.0, 0.0, 0.01)));
  Harness h(params);
  bt::Tree close = h.build(R"(<Grip action="close" effort="0.7" holding="{held}"/>)");
  ASSERT_EQ(h.run(close, 5.0), NodeStatus::Success);
  EXPECT_EQ(close.blackboard().get<bool>("held"), true);
  EXPECT_TRUE(h.ctx.simGripper().state().holding);
  EXPECT_NEAR(h.ctx.simGripper().state().position, 0.03, 0.005);
  EXPECT_EQ(h.ctx.simObjects().held(), 0);

  bt::Tree open = h.build(R"(<Grip action="open" holding="{held}"/>)");
  ASSERT_EQ(h.run(open, 5.0), NodeStatus::Success);
  EXPECT_EQ(open.blackboard().get<bool>("held"), false);
  EXPECT_GT(h.ctx.simGripper().state().position, 0.078);
  EXPECT_EQ(h.ctx.simObjects().held(), -1);
  EXPECT_TRUE(h.ctx.failures().empty());
}

TEST(GripTest, ClosesFullyWithoutAnObject) {
  Harness h;
  bt::Tree tree = h.build(R"(<Grip holding="{held}"/>)");
  double took = 0.0;
  ASSERT_EQ(h.run(tree, 5.0, &took), NodeStatus::Success);
  EXPECT_EQ(tree.blackboard().get<bool>("held"), false);
  EXPECT_LT(h.ctx.simGripper().state().position, 0.002);
  EXPECT_GT(took, 0.7) << "0.08 m at 0.1 m/s";
}

TEST(GripTest, FailsWithoutAGripper) {
  TestRobotContextParams params;
  params.with_gripper = false;
  Harness h(params);
  bt::Tree tree = h.build(R"(<Grip action="open"/>)");
  EXPECT_EQ(tree.tickOnce(), NodeStatus::Failure);
  ASSERT_EQ(h.ctx.failures().size(), 1u);
  EXPECT_EQ(h.ctx.failures()[0].kind, "gripper");
  EXPECT_EQ(h.ctx.failures()[0].message, "no gripper is configured");
}

TEST(GripTest, FailsOnAFaultAndOnTimeout) {
  {
    Harness h;
    bt::Tree tree = h.build(R"(<Grip/>)");
    ASSERT_EQ(tree.tickOnce(), NodeStatus::Running);
    h.ctx.advance(100ms);
    h.ctx.simGripper().injectFault(drivers::FaultCode::kCommunication, "link lost");
    EXPECT_EQ(tree.tickOnce(), NodeStatus::Failure);
    ASSERT_EQ(h.ctx.failures().size(), 1u);
    EXPECT_EQ(h.ctx.failures()[0].message, "gripper fault (communication): link lost");
  }
  {
    Harness h;
    bt::Tree tree = h.build(R"(<Grip timeout="0.2"/>)");
    EXPECT_EQ(h.run(tree, 2.0), NodeStatus::Failure);
    ASSERT_EQ(h.ctx.failures().size(), 1u);
    EXPECT_NE(h.ctx.failures()[0].message.find("the gripper did not close within 0.2 s"),
              std::string::npos)
        << h.ctx.failures()[0].message;
  }
}

// ---- StopArm ------------------------------------------------------------------------------

TEST(StopArmTest, DropsTheJogAndStopsTheArm) {
  Harness h;
  motion::TwistCommand jog;
  jog.linear = Eigen::Vector3d(0.025, 0.0, 0.0);
  h.ctx.commandTwist(jog);
  h.ctx.advance(80ms);
  ASSERT_GT(h.maxJointSpeed(), 1e-3);
  bt::Tree tree = h.build(R"(<StopArm/>)");
  EXPECT_EQ(tree.tickOnce(), NodeStatus::Success);
  EXPECT_FALSE(h.ctx.commandActive());
  h.ctx.advance(500ms);
  EXPECT_LT(h.maxJointSpeed(), 1e-3);
}

// ---- TargetReachable ----------------------------------------------------------------------

TEST(TargetReachableTest, SucceedsInTheWorkspaceAndFailsOutsideOrInObstacles) {
  Harness h;
  const auto check = [&h](const std::string& attrs) {
    bt::Tree tree = h.build("<TargetReachable " + attrs + "/>");
    return tree.tickOnce();
  };
  EXPECT_EQ(check(R"(target="0.5;0.1;0.1")"), NodeStatus::Success);
  EXPECT_EQ(check(R"(target="0.7;-0.3;0.05")"), NodeStatus::Success);
  EXPECT_EQ(check(R"(target="0.5;0.1;0.1" orientation="current")"), NodeStatus::Success);
  EXPECT_EQ(check(R"(target="1.6;0;0.1")"), NodeStatus::Failure);
  EXPECT_EQ(check(R"(target="0.5;0.1;0.1" offset="1.2;0;0")"), NodeStatus::Failure);
  EXPECT_EQ(check(R"(target="0.4;0.1;-0.05")"), NodeStatus::Failure) << "inside the table";
  EXPECT_TRUE(h.ctx.failures().empty()) << "a condition reports nothing";
}

// ---- Load time and setup ------------------------------------------------------------------

TEST(MotionNodesLoadTest, RejectsBadLiteralsWithTheirValues) {
  Harness h;
  const bt::XmlLoader loader(h.registry);
  const auto report = [&loader](const std::string& body) {
    return loader.validateText(treeXml(body), "t.xml").toString();
  };
  EXPECT_NE(report(R"(<PlanAndGo target="0.5;0;0.1" orientation="sideways"/>)")
                .find("port 'orientation' of 'PlanAndGo': must be top|current, not 'sideways'"),
            std::string::npos);
  EXPECT_NE(report(R"(<PlanAndGo target="0.5;0;0.1" speed_scale="1.5"/>)")
                .find("port 'speed_scale' of 'PlanAndGo': must be in (0, 1], not 1.5"),
            std::string::npos);
  EXPECT_NE(report(R"(<PlanAndGo/>)").find("target"), std::string::npos);
  EXPECT_NE(report(R"(<TwistJog frame="world"/>)")
                .find("port 'frame' of 'TwistJog': must be base|tool, not 'world'"),
            std::string::npos);
  EXPECT_NE(report(R"(<TwistJog duration="-1"/>)").find("must not be negative, not -1"),
            std::string::npos);
  EXPECT_NE(report(R"(<Yaw rate="0"/>)").find("port 'rate' of 'Yaw': must be finite and not 0"),
            std::string::npos);
  EXPECT_NE(report(R"(<Grip action="squeeze"/>)")
                .find("port 'action' of 'Grip': must be open|close, not 'squeeze'"),
            std::string::npos);
  EXPECT_NE(report(R"(<Grip effort="2"/>)").find("must be in [0, 1], not 2"), std::string::npos);
  EXPECT_NE(report(R"(<Grip timeout="0"/>)").find("must be > 0, not 0"), std::string::npos);
  EXPECT_NE(report(R"(<GoToPose name="rest"/>)")
                .find("'GoToPose': the pose is given by the port 'pose' ('name' is the node's "
                      "label): write pose=\"rest\""),
            std::string::npos);
  EXPECT_EQ(report(R"(<GoToPose name="back to rest" pose="rest"/>)"), "");
  EXPECT_NE(report(R"(<TargetReachable target="a;b"/>)").find("port 'target'"), std::string::npos);
  EXPECT_EQ(report(R"(<Sequence><PlanAndGo target="{t}"/><GoToPose/><StopArm/></Sequence>)"), "");
}

TEST(MotionNodesLoadTest, ABlackboardValueIsCheckedWhenTicked) {
  Harness h;
  bt::Tree tree = h.build(R"(<PlanAndGo target="0.5;0;0.1" orientation="{o}"/>)");
  tree.blackboard().set<std::string>("o", "sideways");
  try {
    tree.tickOnce();
    FAIL() << "expected a NodeError";
  } catch (const bt::NodeError& e) {
    EXPECT_NE(std::string(e.what()).find("port 'orientation' must be top|current, not 'sideways'"),
              std::string::npos)
        << e.what();
  }
}

TEST(MotionNodesLoadTest, NodesBuildWithoutARobotAndFailWhenTicked) {
  bt::NodeRegistry registry;
  bt::registerBuiltinNodes(registry);
  registerMotionNodes(registry, nullptr);
  ManualClock clock;
  bt::Tree tree = bt::XmlLoader(registry).buildFromText(treeXml(R"(<StopArm/>)"), clock);
  try {
    tree.tickOnce();
    FAIL() << "expected a NodeError";
  } catch (const bt::NodeError& e) {
    EXPECT_NE(std::string(e.what()).find("needs a robot"), std::string::npos) << e.what();
  }
}

TEST(MotionNodesLoadTest, EveryPortHasADescription) {
  Harness h;
  for (const char* id :
       {"PlanAndGo", "GoToPose", "TwistJog", "Yaw", "Grip", "StopArm", "TargetReachable"}) {
    const bt::NodeManifest* m = h.registry.manifest(id);
    ASSERT_NE(m, nullptr) << id;
    EXPECT_FALSE(m->description.empty()) << id;
    for (const bt::PortInfo& p : m->ports)
      EXPECT_FALSE(p.description.empty()) << id << "." << p.name;
  }
  EXPECT_EQ(h.registry.manifest("TargetReachable")->kind, bt::NodeKind::Condition);
  EXPECT_EQ(*h.registry.manifest("Yaw")->findPort("rate")->default_value, "0.25");
  EXPECT_EQ(*h.registry.manifest("TwistJog")->findPort("frame")->default_value, "base");
  EXPECT_EQ(*h.registry.manifest("PlanAndGo")->findPort("offset")->default_value, "0;0;0");
}

}  // namespace
}  // namespace laserbt::laser
