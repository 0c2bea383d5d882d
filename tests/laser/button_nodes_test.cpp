// OnButton (hold / toggle / step) on the shared test context with the paper keyboard layout.
// The child is an instrumented action that counts its starts, ticks and halts.

#include <gtest/gtest.h>

#include <chrono>
#include <map>
#include <string>
#include <string_view>

#include "bt_nodes/laser/laser_nodes.h"
#include "bt_nodes/xml_loader.h"
#include "tests/laser/test_robot_context.h"

namespace laserbt::laser {
namespace {

using bt::NodeStatus;
using std::chrono::milliseconds;
using testing::TestRobotContext;

struct Counts {
  int starts = 0, ticks = 0, halts = 0;
};

/// Stateful action: RUNNING `running_ticks` times (-1: for ever), then `result`.
class ChildNode final : public bt::StatefulActionNode {
 public:
  ChildNode(bt::NodeConfig config, std::map<std::string, Counts>* counts)
      : StatefulActionNode(std::move(config)), counts_(counts) {}
  static bt::PortsList providedPorts() {
    return {bt::InputPort<int>("running_ticks", -1, "RUNNING this many ticks; -1 for ever"),
            bt::InputPort<std::string>("result", "SUCCESS", "then this")};
  }

 protected:
  bt::NodeStatus onStart() override {
    ++(*counts_)[name()].starts;
    remaining_ = getInput<int>("running_ticks").value();
    return step();
  }
  bt::NodeStatus onRunning() override { return step(); }
  void onHalted() override { ++(*counts_)[name()].halts; }

 private:
  bt::NodeStatus step() {
    ++(*counts_)[name()].ticks;
    if (remaining_ < 0) return NodeStatus::Running;
    if (remaining_-- > 0) return NodeStatus::Running;
    return *bt::parseNodeStatus(getInput<std::string>("result").value());
  }
  std::map<std::string, Counts>* counts_;
  int remaining_ = 0;
};

std::string mainTree(std::string_view body) {
  return "<root BTCPP_format=\"4\">\n<BehaviorTree ID=\"Main\">\n" + std::string(body) +
         "\n</BehaviorTree>\n</root>\n";
}

class OnButtonTest : public ::testing::Test {
 protected:
  OnButtonTest() {
    bt::registerBuiltinNodes(registry_);
    registerSpotNodes(registry_, &ctx_);  // this unit only
    bt::NodeManifest child;
    child.id = "Child";
    child.ports = ChildNode::providedPorts();
    registry_.registerBuilder(std::move(child), [this](bt::NodeConfig config) {
      return std::make_unique<ChildNode>(std::move(config), &counts_);
    });
  }
  bt::Tree build(std::string_view body) {
    return loader_.buildFromText(mainTree(body), ctx_.clock());
  }
  Eigen::Vector3d button(const std::string& name) {
    return ctx_.keyboardLayout()->buttonCenterInBase(name);
  }
  /// One 33 ms camera frame with the spot at `p` (or none), then a tick.
  NodeStatus frame(bt::Tree& tree, const std::optional<Eigen::Vector3d>& p) {
    ctx_.manualClock().advance(milliseconds(33));
    if (p) {
      ctx_.showSpot(*p);
    } else {
      ctx_.hideSpot();
    }
    return tree.tickOnce();
  }
  /// Frames for `ms` with the spot at `p`; returns the last status.
  NodeStatus frames(bt::Tree& tree, const std::optional<Eigen::Vector3d>& p, int ms) {
    NodeStatus s = NodeStatus::Idle;
    for (int t = 0; t < ms; t += 33) s = frame(tree, p);
    return s;
  }
  /// Holds the spot on `name` until the tree stops returning FAILURE; returns the elapsed time
  /// [ms] from the first frame on the button (or -1 after 3 s).
  int press(bt::Tree& tree, const std::string& name) {
    for (int t = 0; t <= 3000; t += 33) {
      if (frame(tree, button(name)) != NodeStatus::Failure) return t;
    }
    return -1;
  }

  TestRobotContext ctx_;
  bt::NodeRegistry registry_;
  bt::XmlLoader loader_{registry_};
  std::map<std::string, Counts> counts_;
};

const Eigen::Vector3d kTable{0.45, 0.0, 0.0};  // in the workspace, not on the keyboard

TEST_F(OnButtonTest, HoldWaitsForTheDwellThenRunsTheChild) {
  auto tree = build(R"(<OnButton button="z_plus"><Child name="jog"/></OnButton>)");
  EXPECT_EQ(frames(tree, button("z_plus"), 990), NodeStatus::Failure);  // 30 frames: 0.957 s
  EXPECT_EQ(counts_["jog"].starts, 0);
  EXPECT_EQ(frame(tree, button("z_plus")), NodeStatus::Failure);  // 31st frame: 0.99 s
  EXPECT_EQ(counts_["jog"].starts, 0);
  EXPECT_EQ(frame(tree, button("z_plus")), NodeStatus::Running);  // 32nd frame: 1.023 s
  EXPECT_EQ(counts_["jog"].starts, 1);
  EXPECT_EQ(frames(tree, button("z_plus"), 2000), NodeStatus::Running);
  EXPECT_EQ(counts_["jog"].halts, 0);
}

TEST_F(OnButtonTest, HoldPressTakesTheDwellTime) {
  auto tree = build(R"(<OnButton button="z_plus" dwell="1.0"><Child name="jog"/></OnButton>)");
  // Frames every 33 ms: the 31st frame after the first is 1.023 s later (30 frames = 0.99 s).
  EXPECT_EQ(press(tree, "z_plus"), 31 * 33);
  auto slow = build(R"(<OnButton button="z_plus" dwell="2.0"><Child name="slow"/></OnButton>)");
  frames(slow, kTable, 500);
  EXPECT_EQ(press(slow, "z_plus"), 61 * 33);
}

TEST_F(OnButtonTest, HoldSpotSeenElsewhereHaltsTheChildInTheSameTick) {
  auto tree = build(R"(<OnButton button="z_plus"><Child name="jog"/></OnButton>)");
  ASSERT_GT(press(tree, "z_plus"), 0);
  frames(tree, button("z_plus"), 500);
  ASSERT_EQ(counts_["jog"].halts, 0);
  const int ticks = counts_["jog"].ticks;
  EXPECT_EQ(frame(tree, button("z_minus")), NodeStatus::Failure);  // the neighbour button
  EXPECT_EQ(counts_["jog"].halts, 1);
  EXPECT_EQ(counts_["jog"].ticks, ticks);  // not ticked again
  // Back on the button: a new full dwell before it runs again.
  EXPECT_EQ(press(tree, "z_plus"), 31 * 33);
  EXPECT_EQ(counts_["jog"].starts, 2);
}

TEST_F(OnButtonTest, HoldToleratesADropoutThenHaltsAfterMaxDropout) {
  auto tree =
      build(R"(<OnButton button="z_plus" max_dropout="0.2"><Child name="jog"/></OnButton>)");
  ASSERT_GT(press(tree, "z_plus"), 0);
  // Short dropout (4 frames = 0.132 s): tolerated, the child keeps running.
  EXPECT_EQ(frames(tree, std::nullopt, 132), NodeStatus::Running);
  EXPECT_EQ(frames(tree, button("z_plus"), 200), NodeStatus::Running);
  EXPECT_EQ(counts_["jog"].halts, 0);
  // A long dropout: RUNNING up to 0.2 s after the last frame on the button, then halted.
  int t = 0;
  while (frame(tree, std::nullopt) == NodeStatus::Running) t += 33;
  EXPECT_EQ(t, 6 * 33);  // frames at 33..198 ms tolerated, at 231 ms not
  EXPECT_EQ(counts_["jog"].halts, 1);
}

// A retraction (what the spot pipeline followed was a steady light) halts a hold at once,
// within the dropout tolerance, and a press half done before one needs a full dwell after it.
TEST_F(OnButtonTest, ARetractionHaltsAHoldAtOnceAndRestartsAPress) {
  auto tree =
      build(R"(<OnButton button="z_plus" max_dropout="0.2"><Child name="jog"/></OnButton>)");
  ASSERT_GT(press(tree, "z_plus"), 0);
  EXPECT_EQ(frames(tree, button("z_plus"), 200), NodeStatus::Running);
  ctx_.manualClock().advance(milliseconds(33));
  ctx_.retractSpot();
  EXPECT_EQ(tree.tickOnce(), NodeStatus::Failure);
  EXPECT_EQ(counts_["jog"].halts, 1);

  auto armed = build(R"(<OnButton button="z_minus"><Child name="other"/></OnButton>)");
  EXPECT_EQ(frames(armed, button("z_minus"), 500), NodeStatus::Failure);
  ctx_.manualClock().advance(milliseconds(33));
  ctx_.retractSpot();
  EXPECT_EQ(armed.tickOnce(), NodeStatus::Failure);
  EXPECT_EQ(press(armed, "z_minus"), 31 * 33);  // a full dwell from the spot's return
  EXPECT_EQ(counts_["other"].starts, 1);
}

TEST_F(OnButtonTest, HoldFrozenCameraHaltsTheChild) {
  auto tree = build(R"(<OnButton button="z_plus"><Child name="jog"/></OnButton>)");
  ASSERT_GT(press(tree, "z_plus"), 0);
  // The camera stops: the last frame (on the button) keeps its stamp and goes stale.
  int ticks = 0;
  NodeStatus s = NodeStatus::Running;
  while (s == NodeStatus::Running && ticks < 20) {
    ctx_.manualClock().advance(milliseconds(50));
    s = tree.tickOnce();
    ++ticks;
  }
  EXPECT_EQ(s, NodeStatus::Failure);
  EXPECT_EQ(ticks, 5);  // 0.25 s after the last frame: stale and past max_dropout
  EXPECT_EQ(counts_["jog"].halts, 1);
}

TEST_F(OnButtonTest, HoldReturnsTheChildsResultAndRearmsOnlyAfterTheSpotLeft) {
  auto tree = build(R"(
    <OnButton button="open_gripper">
      <Child name="grip" running_ticks="2" result="FAILURE"/>
    </OnButton>)");
  ASSERT_GT(press(tree, "open_gripper"), 0);  // RUNNING
  EXPECT_EQ(frame(tree, button("open_gripper")), NodeStatus::Running);
  EXPECT_EQ(frame(tree, button("open_gripper")), NodeStatus::Failure);  // the child's FAILURE
  EXPECT_EQ(frames(tree, button("open_gripper"), 3000), NodeStatus::Failure);  // still there
  EXPECT_EQ(counts_["grip"].starts, 1);
  frames(tree, kTable, 100);  // leaves
  EXPECT_EQ(press(tree, "open_gripper"), 31 * 33);
  EXPECT_EQ(counts_["grip"].starts, 2);
}

TEST_F(OnButtonTest, ToggleRunsWhereverTheSpotIsUntilASecondPress) {
  auto tree = build(R"(<OnButton button="yaw_plus" mode="toggle"><Child name="yaw"/></OnButton>)");
  ASSERT_GT(press(tree, "yaw_plus"), 0);
  // Resting on the button after the first press does not stop it: it must leave first.
  EXPECT_EQ(frames(tree, button("yaw_plus"), 3000), NodeStatus::Running);
  EXPECT_EQ(frames(tree, kTable, 1000), NodeStatus::Running);
  EXPECT_EQ(frames(tree, std::nullopt, 1000), NodeStatus::Running);  // the spot may even vanish
  EXPECT_EQ(frames(tree, button("yaw_minus"), 1500), NodeStatus::Running);
  EXPECT_EQ(counts_["yaw"].halts, 0);
  EXPECT_EQ(counts_["yaw"].starts, 1);
  // The second press: halted, SUCCESS, after a full dwell (the child keeps running meanwhile).
  EXPECT_EQ(frames(tree, button("yaw_plus"), 990), NodeStatus::Running);
  EXPECT_EQ(counts_["yaw"].halts, 0);
  NodeStatus s = NodeStatus::Running;
  int t = 0;
  while ((s = frame(tree, button("yaw_plus"))) == NodeStatus::Running && t < 1000) t += 33;
  EXPECT_EQ(s, NodeStatus::Success);
  EXPECT_EQ(counts_["yaw"].halts, 1);
  // Then idle (FAILURE) until the spot leaves and presses again.
  EXPECT_EQ(frames(tree, button("yaw_plus"), 2000), NodeStatus::Failure);
  EXPECT_EQ(counts_["yaw"].starts, 1);
  frames(tree, kTable, 100);
  EXPECT_GT(press(tree, "yaw_plus"), 0);
  EXPECT_EQ(counts_["yaw"].starts, 2);
}

TEST_F(OnButtonTest, ToggleReturnsTheChildsStatusWhenItEnds) {
  auto tree = build(R"(
    <OnButton button="yaw_plus" mode="toggle">
      <Child name="yaw" running_ticks="5" result="FAILURE"/>
    </OnButton>)");
  ASSERT_GT(press(tree, "yaw_plus"), 0);
  EXPECT_EQ(frames(tree, kTable, 4 * 33), NodeStatus::Running);
  EXPECT_EQ(frame(tree, kTable), NodeStatus::Failure);
  EXPECT_EQ(counts_["yaw"].halts, 0);
}

TEST_F(OnButtonTest, HaltingTheDecoratorHaltsTheChild) {
  auto tree = build(R"(<OnButton button="yaw_plus" mode="toggle"><Child name="yaw"/></OnButton>)");
  ASSERT_GT(press(tree, "yaw_plus"), 0);
  frames(tree, kTable, 300);
  tree.haltTree();
  EXPECT_EQ(counts_["yaw"].halts, 1);
  // Halted, it waits for a new press.
  EXPECT_EQ(frames(tree, kTable, 300), NodeStatus::Failure);
  EXPECT_GT(press(tree, "yaw_plus"), 0);
  EXPECT_EQ(counts_["yaw"].starts, 2);
}

TEST_F(OnButtonTest, StepRunsTheChildOnceToCompletionWhereverTheSpotGoes) {
  auto tree = build(R"(
    <OnButton button="close_gripper" mode="step">
      <Child name="close" running_ticks="30"/>
    </OnButton>)");
  ASSERT_GT(press(tree, "close_gripper"), 0);  // tick 1 of the child
  EXPECT_EQ(frames(tree, std::nullopt, 10 * 33), NodeStatus::Running);
  EXPECT_EQ(frames(tree, kTable, 19 * 33), NodeStatus::Running);
  EXPECT_EQ(frame(tree, kTable), NodeStatus::Success);
  EXPECT_EQ(counts_["close"].halts, 0);
  // The spot had left during the run: the next press works right away.
  EXPECT_EQ(press(tree, "close_gripper"), 31 * 33);
  EXPECT_EQ(counts_["close"].starts, 2);
}

TEST_F(OnButtonTest, StepRearmsOnlyAfterTheSpotLeftTheButton) {
  auto tree = build(R"(
    <OnButton button="close_gripper" mode="step">
      <Child name="close" running_ticks="0"/>
    </OnButton>)");
  EXPECT_EQ(press(tree, "close_gripper"), 31 * 33);  // SUCCESS in the press tick
  EXPECT_EQ(tree.status(), NodeStatus::Success);
  EXPECT_EQ(frames(tree, button("close_gripper"), 3000), NodeStatus::Failure);
  EXPECT_EQ(counts_["close"].starts, 1);
  frames(tree, std::nullopt, 300);  // gone longer than max_dropout: left
  EXPECT_EQ(press(tree, "close_gripper"), 31 * 33);
  EXPECT_EQ(counts_["close"].starts, 2);
}

TEST_F(OnButtonTest, ReactiveFallbackOfButtonsRunsThePressedOne) {
  auto tree = build(R"(
    <ReactiveFallback>
      <OnButton button="x_plus"><Child name="xp"/></OnButton>
      <OnButton button="x_minus"><Child name="xm"/></OnButton>
      <AlwaysFailure/>
    </ReactiveFallback>)");
  EXPECT_EQ(frames(tree, kTable, 500), NodeStatus::Failure);
  EXPECT_GT(press(tree, "x_minus"), 0);
  EXPECT_EQ(frames(tree, button("x_minus"), 500), NodeStatus::Running);
  EXPECT_EQ(counts_["xm"].starts, 1);
  EXPECT_EQ(counts_["xp"].starts, 0);
  // Over to x_plus (the row's other button): x_minus stops at once, x_plus after its dwell.
  EXPECT_EQ(frame(tree, button("x_plus")), NodeStatus::Failure);
  EXPECT_EQ(counts_["xm"].halts, 1);
  EXPECT_GT(press(tree, "x_plus"), 0);
  EXPECT_EQ(counts_["xp"].starts, 1);
}

TEST_F(OnButtonTest, EachFrameCountsOnceWhateverTheTickRate) {
  // Three ticks per camera frame (every 11 ms): the dwell is measured on the frames' stamps.
  auto tree = build(R"(<OnButton button="z_plus"><Child name="jog"/></OnButton>)");
  int frames_to_press = 0;
  for (int i = 1; i <= 60 && counts_["jog"].starts == 0; ++i) {
    ctx_.showSpot(button("z_plus"));
    for (int k = 0; k < 3; ++k) {
      tree.tickOnce();
      ctx_.manualClock().advance(milliseconds(11));
    }
    frames_to_press = i;
  }
  EXPECT_EQ(frames_to_press, 32);  // 31 frames after the first: 1.023 s
}

TEST_F(OnButtonTest, UnknownButtonIsANodeErrorListingTheButtons) {
  auto tree = build(R"(<OnButton button="jump"><Child name="c"/></OnButton>)");
  try {
    tree.tickOnce();
    FAIL() << "expected a NodeError";
  } catch (const bt::NodeError& e) {
    EXPECT_EQ(e.path(), "Main/OnButton");
    EXPECT_NE(std::string(e.what()).find("keyboard 'paper_keyboard' has no button 'jump'"),
              std::string::npos)
        << e.what();
  }
}

TEST_F(OnButtonTest, BadLiteralsAreLoadErrorsWithTheLine) {
  auto report = loader_.validateText(
      mainTree("<OnButton button=\"x_plus\" mode=\"sometimes\">\n<Child/>\n</OnButton>"), "t.xml");
  EXPECT_NE(report.toString().find("t.xml:3: error: port 'mode' of 'OnButton': must be "
                                   "hold|toggle|step, not 'sometimes'"),
            std::string::npos)
      << report.toString();
  report = loader_.validateText(
      mainTree("<Sequence>\n<OnButton button=\"x_plus\" dwell=\"0\"><Child/></OnButton>\n"
               "</Sequence>"),
      "t.xml");
  EXPECT_NE(
      report.toString().find("t.xml:4: error: port 'dwell' of 'OnButton': must be > 0, not 0"),
      std::string::npos)
      << report.toString();
  report = loader_.validateText(mainTree("<OnButton><Child/></OnButton>"), "t.xml");
  EXPECT_FALSE(report.ok());
  EXPECT_NE(report.toString().find("button"), std::string::npos) << report.toString();
  report = loader_.validateText(mainTree("<OnButton button=\"x_plus\"><Child/><Child/></OnButton>"),
                                "t.xml");
  EXPECT_FALSE(report.ok());
}

TEST(OnButtonNoRobotTest, FailsWithTheNodePath) {
  bt::NodeRegistry registry;
  bt::registerBuiltinNodes(registry);
  registerSpotNodes(registry, nullptr);
  bt::XmlLoader loader(registry);
  ManualClock clock;
  auto tree = loader.buildFromText(
      mainTree(R"(<OnButton button="x_plus"><AlwaysSuccess/></OnButton>)"), clock);
  try {
    tree.tickOnce();
    FAIL() << "expected a NodeError";
  } catch (const bt::NodeError& e) {
    EXPECT_EQ(std::string(e.what()),
              "Main/OnButton: needs a robot (run it with laserbt run / test-tree)");
  }
}

}  // namespace
}  // namespace laserbt::laser
