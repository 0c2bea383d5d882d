// Spot conditions: SpotSeen, SpotStable, SpotOnKeyboard, SpotInButton, SpotInRegion, on the
// shared test context (ManualClock, paper keyboard layout).

#include <gtest/gtest.h>

#include <chrono>
#include <random>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "bt_nodes/laser/laser_nodes.h"
#include "bt_nodes/xml_loader.h"
#include "tests/laser/test_robot_context.h"

namespace laserbt::laser {
namespace {

using bt::NodeStatus;
using std::chrono::milliseconds;
using testing::TestRobotContext;

std::string mainTree(std::string_view body) {
  return "<root BTCPP_format=\"4\">\n<BehaviorTree ID=\"Main\">\n" + std::string(body) +
         "\n</BehaviorTree>\n</root>\n";
}

/// Builtins + laser nodes on a test context; the camera "runs" at 30 Hz when the test says so.
class SpotNodesTest : public ::testing::Test {
 protected:
  SpotNodesTest() {
    bt::registerBuiltinNodes(registry_);
    registerSpotNodes(registry_, &ctx_);  // this unit only: motion nodes have their own tests
  }
  bt::Tree build(std::string_view body) {
    return loader_.buildFromText(mainTree(body), ctx_.clock());
  }
  /// Moves the clock by `ms` (no device stepping needed for spot conditions).
  void wait(int ms) { ctx_.manualClock().advance(milliseconds(ms)); }
  /// Shows the spot at `p` for `ms`, one observation per 33 ms frame, ticking the tree after
  /// each frame; returns the last status.
  NodeStatus holdSpot(bt::Tree& tree, const Eigen::Vector3d& p, int ms) {
    NodeStatus s = NodeStatus::Idle;
    for (int t = 0; t < ms; t += 33) {
      wait(std::min(33, ms - t));
      ctx_.showSpot(p);
      s = tree.tickOnce();
    }
    return s;
  }
  Eigen::Vector3d button(const std::string& name) {
    return ctx_.keyboardLayout()->buttonCenterInBase(name);
  }

  TestRobotContext ctx_;
  bt::NodeRegistry registry_;
  bt::XmlLoader loader_{registry_};
};

const Eigen::Vector3d kTarget{0.45, 0.05, 0.02};  // in the workspace [m, base_link]

TEST_F(SpotNodesTest, SpotSeenNeedsAFreshSpotAndWritesItsPoint) {
  auto tree = build(R"(<SpotSeen point="{p}"/>)");
  EXPECT_EQ(tree.tickOnce(), NodeStatus::Failure);  // no frame yet
  ctx_.showSpot(kTarget);
  EXPECT_EQ(tree.tickOnce(), NodeStatus::Success);
  const auto p = tree.blackboard().get<bt::Vector3>("p");
  ASSERT_TRUE(p.has_value());
  EXPECT_DOUBLE_EQ(p->x, kTarget.x());
  EXPECT_DOUBLE_EQ(p->y, kTarget.y());
  EXPECT_DOUBLE_EQ(p->z, kTarget.z());
  ctx_.hideSpot();
  EXPECT_EQ(tree.tickOnce(), NodeStatus::Failure);
}

TEST_F(SpotNodesTest, FrozenCameraSpotIsNotSeenOnceOlderThanMaxAge) {
  auto tree = build(R"(<SpotSeen/>)");
  ctx_.showSpot(kTarget);
  wait(200);
  EXPECT_EQ(tree.tickOnce(), NodeStatus::Success);  // exactly max_age old: still fresh
  wait(1);
  EXPECT_EQ(tree.tickOnce(), NodeStatus::Failure);  // same frame, older: not seen
  auto relaxed = build(R"(<SpotSeen max_age="1.0"/>)");
  EXPECT_EQ(relaxed.tickOnce(), NodeStatus::Success);
}

// A stamp later than the clock's reading comes from a driver on another clock: up to
// kMaxStampLead it counts as age 0, beyond it as not fresh (it would keep a frozen camera's
// spot fresh for the whole lead).
TEST_F(SpotNodesTest, SpotStampedAheadOfTheClockIsNotSeenBeyondTheAllowedLead) {
  auto tree = build(R"(<SpotSeen max_age="1.0"/>)");
  perception::SpotObservation obs;
  obs.present = true;
  obs.status = perception::SpotStatus::kPresent;
  obs.point = kTarget;
  obs.sequence = 3;
  obs.stamp = ctx_.clock().now() + perception::kMaxStampLead;
  ctx_.setObservation(obs);
  EXPECT_EQ(tree.tickOnce(), NodeStatus::Success);
  obs.stamp = ctx_.clock().now() + perception::kMaxStampLead + std::chrono::milliseconds(1);
  obs.sequence = 4;
  ctx_.setObservation(obs);
  EXPECT_EQ(tree.tickOnce(), NodeStatus::Failure);
  obs.stamp = ctx_.clock().now() + std::chrono::seconds(5);
  obs.sequence = 5;
  ctx_.setObservation(obs);
  EXPECT_EQ(tree.tickOnce(), NodeStatus::Failure);
}

TEST_F(SpotNodesTest, SpotSeenIgnoresObservationsWithoutASpot) {
  auto tree = build(R"(<SpotSeen/>)");
  perception::SpotObservation no_depth;
  no_depth.status = perception::SpotStatus::kNoDepth;
  no_depth.point = kTarget;
  no_depth.stamp = ctx_.clock().now();
  no_depth.sequence = 7;
  ctx_.setObservation(no_depth);
  EXPECT_EQ(tree.tickOnce(), NodeStatus::Failure);
}

TEST_F(SpotNodesTest, SpotStableAtThePaperDwellOfThreeSecondsNotBefore) {
  auto tree = build(R"(<SpotStable point="{dwell}"/>)");
  ctx_.showSpot(kTarget);
  EXPECT_EQ(tree.tickOnce(), NodeStatus::Failure);
  for (int t = 100; t < 3000; t += 100) {
    wait(100);
    ctx_.showSpot(kTarget);
    ASSERT_EQ(tree.tickOnce(), NodeStatus::Failure) << "at " << t << " ms";
  }
  // 2.9 s so far: still waiting; at 3.0 s stable.
  wait(100);
  ctx_.showSpot(kTarget);
  EXPECT_EQ(tree.tickOnce(), NodeStatus::Success);
  wait(33);
  ctx_.showSpot(kTarget);
  EXPECT_EQ(tree.tickOnce(), NodeStatus::Success);  // and while it still rests
  const auto p = tree.blackboard().get<bt::Vector3>("dwell");
  ASSERT_TRUE(p.has_value());
  EXPECT_NEAR(p->x, kTarget.x(), 1e-12);
}

TEST_F(SpotNodesTest, SpotStablePointIsTheMeanOfJitteredObservations) {
  auto tree = build(R"(<SpotStable radius="0.04" duration="1.0" point="{dwell}"/>)");
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> jitter(-0.01, 0.01);
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  int n = 0;
  NodeStatus s = NodeStatus::Idle;
  for (int t = 0; t <= 1000; t += 50) {
    const Eigen::Vector3d p = kTarget + Eigen::Vector3d(jitter(rng), jitter(rng), 0.0);
    sum += p;
    ++n;
    ctx_.showSpot(p);
    s = tree.tickOnce();
    wait(50);
  }
  ASSERT_EQ(s, NodeStatus::Success);
  const auto p = tree.blackboard().get<bt::Vector3>("dwell");
  ASSERT_TRUE(p.has_value());
  const Eigen::Vector3d mean = sum / n;
  EXPECT_NEAR(p->x, mean.x(), 1e-9);
  EXPECT_NEAR(p->y, mean.y(), 1e-9);
}

TEST_F(SpotNodesTest, SpotStableRestartsWhenTheSpotLeavesTheRadius) {
  auto tree = build(R"(<SpotStable radius="0.04" duration="1.0"/>)");
  EXPECT_EQ(holdSpot(tree, kTarget, 700), NodeStatus::Failure);
  const Eigen::Vector3d moved = kTarget + Eigen::Vector3d(0.05, 0.0, 0.0);  // 5 cm away
  EXPECT_EQ(holdSpot(tree, moved, 700), NodeStatus::Failure);  // 1.4 s total, but restarted
  EXPECT_EQ(holdSpot(tree, moved, 400), NodeStatus::Success);
  // Within the radius: small moves do not restart.
  auto other = build(R"(<SpotStable radius="0.04" duration="1.0"/>)");
  EXPECT_EQ(holdSpot(other, kTarget, 600), NodeStatus::Failure);
  EXPECT_EQ(holdSpot(other, kTarget + Eigen::Vector3d(0.03, 0.0, 0.0), 450), NodeStatus::Success);
}

TEST_F(SpotNodesTest, SpotStableToleratesShortDropoutsButNotLongOnes) {
  auto tree = build(R"(<SpotStable duration="1.0" max_dropout="0.3"/>)");
  EXPECT_EQ(holdSpot(tree, kTarget, 500), NodeStatus::Failure);
  for (int i = 0; i < 5; ++i) {  // 0.25 s without a spot
    wait(50);
    ctx_.hideSpot();
    EXPECT_EQ(tree.tickOnce(), NodeStatus::Failure);
  }
  EXPECT_EQ(holdSpot(tree, kTarget, 300), NodeStatus::Success);  // 1.05 s since the start

  auto lossy = build(R"(<SpotStable duration="1.0" max_dropout="0.3"/>)");
  EXPECT_EQ(holdSpot(lossy, kTarget, 500), NodeStatus::Failure);
  for (int i = 0; i < 8; ++i) {  // 0.4 s without a spot: the dwell ends
    wait(50);
    ctx_.hideSpot();
    lossy.tickOnce();
  }
  EXPECT_EQ(holdSpot(lossy, kTarget, 300), NodeStatus::Failure);
  EXPECT_EQ(holdSpot(lossy, kTarget, 750), NodeStatus::Success);
}

// The pipeline retracts a track that turns out to be a steady light (an LED followed until
// the steady-light filter knew it): the dwell held so far was the light's.
TEST_F(SpotNodesTest, SpotStableStartsAgainAfterARetraction) {
  auto tree = build(R"(<SpotStable duration="1.0" max_dropout="0.3"/>)");
  EXPECT_EQ(holdSpot(tree, kTarget, 500), NodeStatus::Failure);
  wait(50);
  ctx_.retractSpot();  // within the dropout tolerance, but a retraction
  EXPECT_EQ(tree.tickOnce(), NodeStatus::Failure);
  EXPECT_EQ(holdSpot(tree, kTarget, 300), NodeStatus::Failure);  // was a success without it
  EXPECT_EQ(holdSpot(tree, kTarget, 600), NodeStatus::Failure);  // 0.9 s since it came back
  EXPECT_EQ(holdSpot(tree, kTarget, 150), NodeStatus::Success);
  // A retraction seen only while the node was not ticked counts as well.
  auto later = build(R"(<SpotStable duration="1.0" max_dropout="0.3"/>)");
  EXPECT_EQ(holdSpot(later, kTarget, 500), NodeStatus::Failure);
  wait(30);
  ctx_.retractSpot();
  wait(30);
  ctx_.showSpot(kTarget);  // the next frame already has a spot again, with the new count
  EXPECT_EQ(later.tickOnce(), NodeStatus::Failure);
  EXPECT_EQ(holdSpot(later, kTarget, 900), NodeStatus::Failure);
  EXPECT_EQ(holdSpot(later, kTarget, 150), NodeStatus::Success);
}

TEST_F(SpotNodesTest, SpotStableCompletesOnlyOnAFrameThatSeesTheSpot) {
  auto tree = build(R"(<SpotStable duration="1.0" max_dropout="0.3"/>)");
  ctx_.showSpot(kTarget);
  tree.tickOnce();
  EXPECT_EQ(holdSpot(tree, kTarget, 900), NodeStatus::Failure);  // 0.9 s
  for (int i = 0; i < 5; ++i) {  // the dwell time passes while the spot is gone
    wait(50);
    ctx_.hideSpot();
    EXPECT_EQ(tree.tickOnce(), NodeStatus::Failure) << "tick " << i;
  }
  wait(10);
  ctx_.showSpot(kTarget);  // back within the tolerated dropout: the dwell goes on, complete
  EXPECT_EQ(tree.tickOnce(), NodeStatus::Success);
  wait(50);
  ctx_.hideSpot();  // a dropout after the dwell completed keeps it
  EXPECT_EQ(tree.tickOnce(), NodeStatus::Success);
}

TEST_F(SpotNodesTest, SpotStableFrozenCameraIsADropoutNotAStillSpot) {
  auto tree = build(R"(<SpotStable duration="1.0"/>)");
  ctx_.showSpot(kTarget);
  EXPECT_EQ(tree.tickOnce(), NodeStatus::Failure);
  for (int i = 0; i < 40; ++i) {  // the camera froze: the same frame for 2 s
    wait(50);
    ASSERT_EQ(tree.tickOnce(), NodeStatus::Failure) << "tick " << i;
  }
}

TEST_F(SpotNodesTest, SpotStableCountsEachObservationOnce) {
  // One frame ticked many times must not outweigh the frames around it in the mean.
  auto tree = build(R"(<SpotStable radius="0.04" duration="0.5" point="{dwell}"/>)");
  const Eigen::Vector3d a = kTarget;
  const Eigen::Vector3d b = kTarget + Eigen::Vector3d(0.02, 0.0, 0.0);
  ctx_.showSpot(a);
  for (int i = 0; i < 50; ++i) tree.tickOnce();  // the same frame, 50 ticks
  NodeStatus s = NodeStatus::Idle;
  for (int t = 0; t < 600; t += 100) {
    wait(100);
    ctx_.showSpot(b);
    s = tree.tickOnce();
  }
  ASSERT_EQ(s, NodeStatus::Success);
  const auto p = tree.blackboard().get<bt::Vector3>("dwell");
  ASSERT_TRUE(p.has_value());
  EXPECT_NEAR(p->x, (a.x() + 6 * b.x()) / 7.0, 1e-9);  // 1 frame of a, 6 of b
}

TEST_F(SpotNodesTest, SpotStableNeedsANewDwellAfterNotBeingTicked) {
  // Sequence: the condition, then a 2 s action; afterwards the spot must dwell again in full.
  auto tree = build(R"(
    <Sequence>
      <SpotStable duration="1.0"/>
      <Sleep msec="2000"/>
    </Sequence>)");
  int first_running = -1, success = -1, second_running = -1;
  for (int t = 33; t <= 6000; t += 33) {
    wait(33);
    ctx_.showSpot(kTarget);
    const NodeStatus s = tree.tickOnce();
    if (s == NodeStatus::Running && first_running < 0) first_running = t;
    if (s == NodeStatus::Success && success < 0) success = t;
    if (s == NodeStatus::Running && success > 0 && second_running < 0) second_running = t;
  }
  EXPECT_NEAR(first_running, 1033, 40);  // dwell from the first frame at 33 ms
  EXPECT_NEAR(success, first_running + 2000, 40);
  // The spot never moved, yet the second run waited for a full dwell after the Sleep.
  ASSERT_GT(second_running, 0);
  EXPECT_GE(second_running - success, 1000);
  EXPECT_LE(second_running - success, 1100);
}

TEST_F(SpotNodesTest, SpotOnKeyboardReportsTheButtonUnderTheSpot) {
  auto tree = build(R"(<SpotOnKeyboard button="{b}"/>)");
  ctx_.showSpot(button("z_minus"));
  EXPECT_EQ(tree.tickOnce(), NodeStatus::Success);
  EXPECT_EQ(tree.blackboard().get<std::string>("b").value_or("?"), "z_minus");
  ctx_.showSpot(kTarget);  // on the table, not on the keyboard
  EXPECT_EQ(tree.tickOnce(), NodeStatus::Failure);
  EXPECT_EQ(tree.blackboard().get<std::string>("b").value_or("?"), "");
}

TEST_F(SpotNodesTest, SpotOnKeyboardRejectsPointsOffThePlane) {
  auto tree = build(R"(<SpotOnKeyboard/>)");
  const Eigen::Vector3d c = button("open_gripper");
  ctx_.showSpot(c + Eigen::Vector3d(0, 0, 0.029));  // within the 0.03 m plane tolerance
  EXPECT_EQ(tree.tickOnce(), NodeStatus::Success);
  ctx_.showSpot(c + Eigen::Vector3d(0, 0, 0.05));  // a hand or the arm above the sheet
  EXPECT_EQ(tree.tickOnce(), NodeStatus::Failure);
}

TEST_F(SpotNodesTest, SpotOnKeyboardMarginGrowsTheButtons) {
  // The keyboard lies yaw 90 deg: sheet +y is base -x. The top row (x_plus) ends at sheet
  // y = 0.198 + 0.0495, i.e. base x = 0.45 - 0.2475.
  const Eigen::Vector3d outside{0.45 - 0.2475 - 0.01, 0.45, 0.0};  // 1 cm beyond the top edge
  auto strict = build(R"(<SpotOnKeyboard button="{b}"/>)");
  auto grown = build(R"(<SpotOnKeyboard margin="0.02" button="{b}"/>)");
  ctx_.showSpot(outside);
  EXPECT_EQ(strict.tickOnce(), NodeStatus::Failure);
  EXPECT_EQ(grown.tickOnce(), NodeStatus::Success);
  EXPECT_EQ(grown.blackboard().get<std::string>("b").value_or("?"), "");  // near, not on one
}

TEST_F(SpotNodesTest, SpotOnKeyboardFailsWithoutALayout) {
  auto tree = build(R"(<SpotOnKeyboard/>)");
  ctx_.showSpot(button("x_plus"));
  ctx_.setLayout(nullptr);
  EXPECT_EQ(tree.tickOnce(), NodeStatus::Failure);
}

TEST_F(SpotNodesTest, SpotInButtonAfterOneSecondOnTheButton) {
  auto tree = build(R"(<SpotInButton button="y_plus"/>)");
  ctx_.showSpot(button("y_plus"));
  EXPECT_EQ(tree.tickOnce(), NodeStatus::Failure);
  EXPECT_EQ(holdSpot(tree, button("y_plus"), 990), NodeStatus::Failure);  // 0.99 s
  wait(10);
  ctx_.showSpot(button("y_plus"));
  EXPECT_EQ(tree.tickOnce(), NodeStatus::Success);                        // 1.0 s
  EXPECT_EQ(holdSpot(tree, button("y_plus"), 100), NodeStatus::Success);  // still on it
  // Seen elsewhere: the press is over at once, and the next one needs a full dwell.
  wait(33);
  ctx_.showSpot(button("y_minus"));
  EXPECT_EQ(tree.tickOnce(), NodeStatus::Failure);
  EXPECT_EQ(holdSpot(tree, button("y_plus"), 900), NodeStatus::Failure);
  EXPECT_EQ(holdSpot(tree, button("y_plus"), 150), NodeStatus::Success);
}

TEST_F(SpotNodesTest, SpotInButtonOtherButtonsDoNotCount) {
  auto tree = build(R"(<SpotInButton button="x_plus"/>)");
  EXPECT_EQ(holdSpot(tree, button("x_minus"), 2000), NodeStatus::Failure);
}

TEST_F(SpotNodesTest, SpotInButtonToleratesShortDropouts) {
  auto tree = build(R"(<SpotInButton button="x_plus" max_dropout="0.3"/>)");
  EXPECT_EQ(holdSpot(tree, button("x_plus"), 500), NodeStatus::Failure);
  for (int i = 0; i < 4; ++i) {  // 0.2 s without a spot
    wait(50);
    ctx_.hideSpot();
    tree.tickOnce();
  }
  EXPECT_EQ(holdSpot(tree, button("x_plus"), 300), NodeStatus::Failure);  // 0.97 s
  EXPECT_EQ(holdSpot(tree, button("x_plus"), 100), NodeStatus::Success);
}

TEST_F(SpotNodesTest, SpotInButtonStartsAgainAfterARetraction) {
  auto tree = build(R"(<SpotInButton button="x_plus" max_dropout="0.3"/>)");
  EXPECT_EQ(holdSpot(tree, button("x_plus"), 500), NodeStatus::Failure);
  wait(50);
  ctx_.retractSpot();
  tree.tickOnce();
  EXPECT_EQ(holdSpot(tree, button("x_plus"), 400), NodeStatus::Failure);  // was a press without it
  EXPECT_EQ(holdSpot(tree, button("x_plus"), 500), NodeStatus::Failure);  // 0.9 s since
  EXPECT_EQ(holdSpot(tree, button("x_plus"), 150), NodeStatus::Success);
}

TEST_F(SpotNodesTest, SpotInButtonCompletesOnlyOnAFrameOnTheButton) {
  auto tree = build(R"(<SpotInButton button="x_plus" max_dropout="0.3"/>)");
  ctx_.showSpot(button("x_plus"));
  tree.tickOnce();
  EXPECT_EQ(holdSpot(tree, button("x_plus"), 900), NodeStatus::Failure);
  for (int i = 0; i < 5; ++i) {  // the dwell time passes while the spot is gone
    wait(50);
    ctx_.hideSpot();
    EXPECT_EQ(tree.tickOnce(), NodeStatus::Failure) << "tick " << i;
  }
  wait(10);
  ctx_.showSpot(button("x_plus"));
  EXPECT_EQ(tree.tickOnce(), NodeStatus::Success);
  wait(50);
  ctx_.hideSpot();
  EXPECT_EQ(tree.tickOnce(), NodeStatus::Success);  // a short dropout keeps the press
}

TEST_F(SpotNodesTest, SpotInButtonUnknownButtonNamesTheLayoutsButtons) {
  auto tree = build(R"(<SpotInButton button="jump"/>)");
  ctx_.showSpot(button("x_plus"));
  try {
    tree.tickOnce();
    FAIL() << "expected a NodeError";
  } catch (const bt::NodeError& e) {
    EXPECT_EQ(e.path(), "Main/SpotInButton");
    EXPECT_NE(std::string(e.what()).find("has no button 'jump' (buttons: x_plus, x_minus"),
              std::string::npos)
        << e.what();
  }
}

TEST_F(SpotNodesTest, SpotInRegionDefaultsToTheWorkspace) {
  auto tree = build(R"(<SpotInRegion/>)");
  ctx_.showSpot(kTarget);
  EXPECT_EQ(tree.tickOnce(), NodeStatus::Success);
  ctx_.showSpot(button("x_plus"));  // the keyboard is outside the workspace
  EXPECT_EQ(tree.tickOnce(), NodeStatus::Failure);
  ctx_.showSpot({0.45, 0.0, 0.45});  // above it
  EXPECT_EQ(tree.tickOnce(), NodeStatus::Failure);
  auto box = build(R"(<SpotInRegion min="0.4;0.0;0.0" max="0.5;0.1;0.1"/>)");
  ctx_.showSpot(kTarget);
  EXPECT_EQ(box.tickOnce(), NodeStatus::Success);
  ctx_.showSpot({0.39, 0.05, 0.02});
  EXPECT_EQ(box.tickOnce(), NodeStatus::Failure);
  ctx_.showSpot(kTarget);
  wait(250);  // stale
  EXPECT_EQ(box.tickOnce(), NodeStatus::Failure);
}

TEST_F(SpotNodesTest, PortWithoutAValueIsANodeErrorNamingThePort) {
  auto tree = build(R"(<SpotSeen max_age="{age}"/>)");
  ctx_.showSpot(kTarget);
  try {
    tree.tickOnce();
    FAIL() << "expected a NodeError";
  } catch (const bt::NodeError& e) {
    EXPECT_EQ(e.path(), "Main/SpotSeen");
    EXPECT_NE(std::string(e.what()).find("port 'max_age'"), std::string::npos) << e.what();
  }
  tree.blackboard().set<double>("age", -1.0);  // the blackboard can hand in what XML may not
  try {
    tree.tickOnce();
    FAIL() << "expected a NodeError";
  } catch (const bt::NodeError& e) {
    EXPECT_EQ(std::string(e.what()), "Main/SpotSeen: port 'max_age' must be > 0, not -1");
  }
  tree.blackboard().set<double>("age", 0.5);
  EXPECT_EQ(tree.tickOnce(), NodeStatus::Success);
}

void expectLoadError(bt::XmlLoader& loader, const std::string& xml, const std::string& text) {
  const auto report = loader.validateText(xml, "t.xml");
  EXPECT_FALSE(report.ok());
  EXPECT_NE(report.toString().find(text), std::string::npos) << report.toString();
}

TEST_F(SpotNodesTest, BadLiteralsAreLoadErrorsWithTheLine) {
  expectLoadError(loader_, mainTree(R"(<SpotStable duration="0"/>)"),
                  "t.xml:3: error: port 'duration' of 'SpotStable': must be > 0, not 0");
  expectLoadError(loader_, mainTree("<Sequence>\n<SpotSeen max_age=\"-1\"/>\n</Sequence>"),
                  "t.xml:4: error: port 'max_age' of 'SpotSeen': must be > 0, not -1");
  expectLoadError(loader_, mainTree(R"(<SpotOnKeyboard margin="-0.01"/>)"),
                  "t.xml:3: error: port 'margin' of 'SpotOnKeyboard': must not be negative");
  expectLoadError(loader_, mainTree(R"(<SpotInButton/>)"), "t.xml:3: error:");
  expectLoadError(loader_, mainTree(R"(<SpotInRegion min="1;0;0" max="0.5;1;1"/>)"),
                  "t.xml:3: error: 'SpotInRegion': min '1;0;0' must not exceed max '0.5;1;1'");
}

// The catalogue's contract for tree authors: IDs, kinds, port names and defaults.
TEST(SpotNodesCatalogueTest, RegisterLaserNodesHasEveryNodeWithItsPortsAndDefaults) {
  bt::NodeRegistry registry;
  bt::registerBuiltinNodes(registry);
  registerLaserNodes(registry, nullptr);
  struct Expect {
    const char* id;
    bt::NodeKind kind;
    std::vector<std::pair<const char*, const char*>> ports;  // name, default ("" = none)
  };
  const std::vector<Expect> expected = {
      {"SpotSeen", bt::NodeKind::Condition, {{"max_age", "0.2"}, {"point", ""}}},
      {"SpotStable",
       bt::NodeKind::Condition,
       {{"radius", "0.04"},
        {"duration", "3"},
        {"max_dropout", "0.5"},
        {"max_age", "0.2"},
        {"point", ""}}},
      {"SpotOnKeyboard",
       bt::NodeKind::Condition,
       {{"max_age", "0.2"}, {"margin", "0"}, {"button", ""}}},
      {"SpotInButton",
       bt::NodeKind::Condition,
       {{"button", ""}, {"dwell", "1"}, {"max_dropout", "0.5"}, {"max_age", "0.2"}}},
      {"SpotInRegion",
       bt::NodeKind::Condition,
       {{"min", "0.15;-0.35;-0.02"}, {"max", "0.75;0.35;0.4"}, {"max_age", "0.2"}}},
      {"GripperOpen", bt::NodeKind::Condition, {{"min_opening", "0.9"}}},
      {"GripperClosed", bt::NodeKind::Condition, {{"max_opening", "0.1"}}},
      {"GripperHolding", bt::NodeKind::Condition, {}},
      {"UserFeedback", bt::NodeKind::Action, {{"beep", "confirm"}, {"say", ""}}},
      {"SetSpeedScale", bt::NodeKind::Action, {{"scale", "1"}}},
      {"OnButton",
       bt::NodeKind::Decorator,
       {{"button", ""},
        {"mode", "hold"},
        {"dwell", "1"},
        {"max_dropout", "0.2"},
        {"max_age", "0.2"}}},
  };
  for (const Expect& e : expected) {
    SCOPED_TRACE(e.id);
    const bt::NodeManifest* m = registry.manifest(e.id);
    ASSERT_NE(m, nullptr);
    EXPECT_EQ(m->kind, e.kind);
    EXPECT_FALSE(m->description.empty());
    ASSERT_EQ(m->ports.size(), e.ports.size());
    for (const auto& [name, def] : e.ports) {
      const bt::PortInfo* p = m->findPort(name);
      ASSERT_NE(p, nullptr) << name;
      EXPECT_FALSE(p->description.empty()) << name;
      if (std::string(def).empty()) continue;
      ASSERT_TRUE(p->default_value.has_value()) << name;
      // Compare as values: "3" and "3.0" are the same default.
      if (p->type->name == "double") {
        EXPECT_DOUBLE_EQ(bt::Convert<double>::fromString(*p->default_value),
                         bt::Convert<double>::fromString(def))
            << name;
      } else {
        EXPECT_EQ(*p->default_value, def) << name;
      }
    }
  }
  EXPECT_TRUE(registry.manifest("SpotInButton")->findPort("button")->required());
  EXPECT_TRUE(registry.manifest("OnButton")->findPort("button")->required());
}

TEST(SpotNodesNoRobotTest, NodesBuildWithoutAContextAndFailWithTheirPath) {
  bt::NodeRegistry registry;
  bt::registerBuiltinNodes(registry);
  registerSpotNodes(registry, nullptr);
  bt::XmlLoader loader(registry);
  ManualClock clock;
  auto tree = loader.buildFromText(mainTree("<Sequence>\n<SpotStable/>\n</Sequence>"), clock);
  try {
    tree.tickOnce();
    FAIL() << "expected a NodeError";
  } catch (const bt::NodeError& e) {
    EXPECT_EQ(std::string(e.what()),
              "Main/Sequence/SpotStable: needs a robot (run it with laserbt run / test-tree)");
  }
}

}  // namespace
}  // namespace laserbt::laser
