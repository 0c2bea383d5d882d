// GripperOpen / GripperClosed / GripperHolding, UserFeedback and SetSpeedScale on the shared
// test context (simulated beak gripper: 0.08 m opening, jaws at 0.1 m/s, starts open).

#include <gtest/gtest.h>

#include <chrono>
#include <string>
#include <string_view>

#include "bt_nodes/laser/laser_nodes.h"
#include "bt_nodes/xml_loader.h"
#include "motion/reference_scene.h"
#include "motion/robot_model.h"
#include "tests/laser/test_robot_context.h"

namespace laserbt::laser {
namespace {

using bt::NodeStatus;
using std::chrono::milliseconds;
using testing::TestRobotContext;
using testing::TestRobotContextParams;

std::string mainTree(std::string_view body) {
  return "<root BTCPP_format=\"4\">\n<BehaviorTree ID=\"Main\">\n" + std::string(body) +
         "\n</BehaviorTree>\n</root>\n";
}

/// An upright 3 cm cylinder just below the tool at the reference home pose.
drivers::sim::world::WorldObject objectBetweenTheJaws() {
  const motion::RobotModel model = motion::RobotModel::reference();
  const Eigen::Vector3d tool =
      model.toolPose(motion::referenceHomeConfiguration(model)).translation();
  drivers::sim::world::WorldObject o;
  o.name = "cylinder";
  o.X_BaseObject.translation() = tool + Eigen::Vector3d(0.0, 0.0, 0.01);
  drivers::sim::world::ObjectPart part;
  part.shape = drivers::sim::world::PartShape::kCylinder;
  part.dims = Eigen::Vector3d(0.015, 0.04, 0.0);  // radius, height [m]
  o.parts.push_back(part);
  return o;
}

class Rig {
 public:
  explicit Rig(TestRobotContextParams params = {}) : ctx(std::move(params)) {
    bt::registerBuiltinNodes(registry);
    registerSpotNodes(registry, &ctx);  // this unit only
  }
  NodeStatus tickOnce(std::string_view body) {
    auto tree = loader.buildFromText(mainTree(body), ctx.clock());
    return tree.tickOnce();
  }
  std::string loadErrors(std::string_view body) {
    return loader.validateText(mainTree(body), "t.xml").toString();
  }

  TestRobotContext ctx;
  bt::NodeRegistry registry;
  bt::XmlLoader loader{registry};
};

TEST(GripperConditionsTest, OpenAtStart) {
  Rig rig;
  EXPECT_EQ(rig.tickOnce("<GripperOpen/>"), NodeStatus::Success);
  EXPECT_EQ(rig.tickOnce("<GripperClosed/>"), NodeStatus::Failure);
  EXPECT_EQ(rig.tickOnce("<GripperHolding/>"), NodeStatus::Failure);
}

TEST(GripperConditionsTest, ClosedWithNothingBetweenTheJaws) {
  Rig rig;
  ASSERT_EQ(rig.ctx.simGripper().close(0.5), drivers::CommandStatus::kAccepted);
  rig.ctx.advance(milliseconds(1000));  // 0.08 m at 0.1 m/s
  EXPECT_EQ(rig.tickOnce("<GripperOpen/>"), NodeStatus::Failure);
  EXPECT_EQ(rig.tickOnce("<GripperClosed/>"), NodeStatus::Success);
  EXPECT_EQ(rig.tickOnce("<GripperHolding/>"), NodeStatus::Failure);
}

TEST(GripperConditionsTest, ThresholdsAreFractionsOfTheMaximumOpening) {
  Rig rig;
  rig.ctx.simGripper().close(0.5);
  rig.ctx.advance(milliseconds(400));  // 0.04 m left: half open
  ASSERT_NEAR(rig.ctx.simGripper().state().position, 0.04, 0.002);
  EXPECT_EQ(rig.tickOnce("<GripperOpen/>"), NodeStatus::Failure);
  EXPECT_EQ(rig.tickOnce(R"(<GripperOpen min_opening="0.45"/>)"), NodeStatus::Success);
  EXPECT_EQ(rig.tickOnce(R"(<GripperOpen min_opening="0.55"/>)"), NodeStatus::Failure);
  EXPECT_EQ(rig.tickOnce("<GripperClosed/>"), NodeStatus::Failure);
  EXPECT_EQ(rig.tickOnce(R"(<GripperClosed max_opening="0.55"/>)"), NodeStatus::Success);
  EXPECT_EQ(rig.tickOnce(R"(<GripperClosed max_opening="0.45"/>)"), NodeStatus::Failure);
}

TEST(GripperConditionsTest, HoldingCountsAsClosedNotOpen) {
  TestRobotContextParams params;
  params.objects.push_back(objectBetweenTheJaws());
  Rig rig(std::move(params));
  rig.ctx.simGripper().close(0.7);
  rig.ctx.advance(milliseconds(1000));
  ASSERT_TRUE(rig.ctx.simGripper().state().holding);
  ASSERT_GT(rig.ctx.simGripper().state().position, 0.02);  // stopped on the 3 cm part
  EXPECT_EQ(rig.tickOnce("<GripperHolding/>"), NodeStatus::Success);
  EXPECT_EQ(rig.tickOnce("<GripperClosed/>"), NodeStatus::Success);
  EXPECT_EQ(rig.tickOnce(R"(<GripperOpen min_opening="0.1"/>)"), NodeStatus::Failure);
  rig.ctx.simGripper().open();
  rig.ctx.advance(milliseconds(1000));
  EXPECT_EQ(rig.tickOnce("<GripperHolding/>"), NodeStatus::Failure);
  EXPECT_EQ(rig.tickOnce("<GripperOpen/>"), NodeStatus::Success);
}

TEST(GripperConditionsTest, AllFailWithoutAGripper) {
  TestRobotContextParams params;
  params.with_gripper = false;
  Rig rig(std::move(params));
  EXPECT_EQ(rig.tickOnce("<GripperOpen/>"), NodeStatus::Failure);
  EXPECT_EQ(rig.tickOnce("<GripperClosed/>"), NodeStatus::Failure);
  EXPECT_EQ(rig.tickOnce("<GripperHolding/>"), NodeStatus::Failure);
}

TEST(GripperConditionsTest, FractionOutsideZeroToOneIsALoadError) {
  Rig rig;
  EXPECT_NE(rig.loadErrors(R"(<GripperOpen min_opening="1.5"/>)")
                .find("t.xml:3: error: port 'min_opening' of 'GripperOpen': must be in [0, 1], "
                      "not 1.5"),
            std::string::npos);
  EXPECT_NE(rig.loadErrors(R"(<GripperClosed max_opening="-0.1"/>)")
                .find("t.xml:3: error: port 'max_opening' of 'GripperClosed'"),
            std::string::npos);
}

TEST(UserFeedbackTest, BeepsAndSpeaks) {
  Rig rig;
  EXPECT_EQ(rig.tickOnce(R"(<UserFeedback/>)"), NodeStatus::Success);
  EXPECT_EQ(rig.tickOnce(R"(<UserFeedback beep="warning" say="target set"/>)"),
            NodeStatus::Success);
  EXPECT_EQ(rig.tickOnce(R"(<UserFeedback beep="none" say="open"/>)"), NodeStatus::Success);
  EXPECT_EQ(rig.tickOnce(R"(<UserFeedback beep="error"/>)"), NodeStatus::Success);
  const auto beeps = rig.ctx.recordingFeedback()->beeps();
  ASSERT_EQ(beeps.size(), 3u);
  EXPECT_EQ(beeps[0], drivers::BeepKind::kConfirm);  // the default
  EXPECT_EQ(beeps[1], drivers::BeepKind::kWarning);
  EXPECT_EQ(beeps[2], drivers::BeepKind::kError);
  const auto spoken = rig.ctx.recordingFeedback()->spoken();
  ASSERT_EQ(spoken.size(), 2u);
  EXPECT_EQ(spoken[0], "target set");
  EXPECT_EQ(spoken[1], "open");
}

TEST(UserFeedbackTest, SucceedsWithoutAFeedbackDevice) {
  TestRobotContextParams params;
  params.with_feedback = false;
  Rig rig(std::move(params));
  EXPECT_EQ(rig.tickOnce(R"(<UserFeedback beep="info" say="hello"/>)"), NodeStatus::Success);
}

TEST(UserFeedbackTest, UnknownBeepIsALoadErrorOrANodeErrorFromTheBlackboard) {
  Rig rig;
  EXPECT_NE(rig.loadErrors(R"(<UserFeedback beep="loud"/>)")
                .find("t.xml:3: error: port 'beep' of 'UserFeedback': must be "
                      "info|confirm|warning|error|none, not 'loud'"),
            std::string::npos);
  auto bb = bt::Blackboard::create();
  bb->set<std::string>("kind", "loud");
  auto tree =
      rig.loader.buildFromText(mainTree(R"(<UserFeedback beep="{kind}"/>)"), rig.ctx.clock(), bb);
  try {
    tree.tickOnce();
    FAIL() << "expected a NodeError";
  } catch (const bt::NodeError& e) {
    EXPECT_EQ(std::string(e.what()),
              "Main/UserFeedback: port 'beep' must be info|confirm|warning|error|none, not "
              "'loud'");
  }
}

TEST(SetSpeedScaleTest, SetsTheContextsScale) {
  Rig rig;
  EXPECT_DOUBLE_EQ(rig.ctx.speedScale(), 1.0);
  EXPECT_EQ(rig.tickOnce(R"(<SetSpeedScale scale="0.5"/>)"), NodeStatus::Success);
  EXPECT_DOUBLE_EQ(rig.ctx.speedScale(), 0.5);
  EXPECT_EQ(rig.tickOnce(R"(<SetSpeedScale/>)"), NodeStatus::Success);
  EXPECT_DOUBLE_EQ(rig.ctx.speedScale(), 1.0);
}

TEST(SetSpeedScaleTest, ScaleOutsideZeroToOneIsALoadErrorWithTheLine) {
  Rig rig;
  EXPECT_NE(rig.loadErrors(R"(<SetSpeedScale scale="0"/>)")
                .find("t.xml:3: error: port 'scale' of 'SetSpeedScale': must be in (0, 1], not 0"),
            std::string::npos);
  EXPECT_NE(rig.loadErrors("<Sequence>\n<AlwaysSuccess/>\n<SetSpeedScale scale=\"1.5\"/>\n"
                           "</Sequence>")
                .find("t.xml:5: error: port 'scale' of 'SetSpeedScale': must be in (0, 1], "
                      "not 1.5"),
            std::string::npos);
}

TEST(SetSpeedScaleTest, BadScaleFromTheBlackboardIsANodeError) {
  Rig rig;
  auto bb = bt::Blackboard::create();
  bb->set<double>("s", 0.0);
  auto tree =
      rig.loader.buildFromText(mainTree(R"(<SetSpeedScale scale="{s}"/>)"), rig.ctx.clock(), bb);
  try {
    tree.tickOnce();
    FAIL() << "expected a NodeError";
  } catch (const bt::NodeError& e) {
    EXPECT_EQ(std::string(e.what()), "Main/SetSpeedScale: port 'scale' must be in (0, 1], not 0");
  }
  EXPECT_DOUBLE_EQ(rig.ctx.speedScale(), 1.0);
}

TEST(GripperNodesNoRobotTest, FailWithTheNodePath) {
  bt::NodeRegistry registry;
  bt::registerBuiltinNodes(registry);
  registerSpotNodes(registry, nullptr);
  bt::XmlLoader loader(registry);
  ManualClock clock;
  for (const char* id :
       {"GripperOpen", "GripperClosed", "GripperHolding", "UserFeedback", "SetSpeedScale"}) {
    auto tree = loader.buildFromText(mainTree("<" + std::string(id) + "/>"), clock);
    try {
      tree.tickOnce();
      ADD_FAILURE() << id << ": expected a NodeError";
    } catch (const bt::NodeError& e) {
      EXPECT_EQ(std::string(e.what()), "Main/" + std::string(id) +
                                           ": needs a robot (run it with laserbt run / test-tree)");
    }
  }
}

}  // namespace
}  // namespace laserbt::laser
