// Leaf nodes (AlwaysSuccess/Failure, Sleep, SetBlackboard, Script, ScriptCondition) and the
// pre/post-condition attributes every node accepts.

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "bt_nodes/tree.h"
#include "tests/bt_nodes/bt_test_support.h"

namespace laserbt::bt {
namespace {

using testing::Harness;
constexpr auto kRunning = NodeStatus::Running;
constexpr auto kSuccess = NodeStatus::Success;
constexpr auto kFailure = NodeStatus::Failure;
constexpr auto kSkipped = NodeStatus::Skipped;

class LeavesTest : public ::testing::Test {
 protected:
  // The NodeError a tick throws; fails the test when there is none.
  NodeError tickError(Tree& tree) {
    try {
      tree.tickOnce();
    } catch (const NodeError& e) {
      return e;
    }
    ADD_FAILURE() << "tick did not throw";
    return NodeError("", "");
  }
  Harness h;
};

TEST_F(LeavesTest, AlwaysSuccessAndAlwaysFailure) {
  auto s = h.build("<AlwaysSuccess/>");
  auto f = h.build("<AlwaysFailure/>");
  EXPECT_EQ(s.tickOnce(), kSuccess);
  EXPECT_EQ(f.tickOnce(), kFailure);
  EXPECT_EQ(s.root().kind(), NodeKind::Action);
}

TEST_F(LeavesTest, SleepIsRunningUntilExactlyMsec) {
  auto tree = h.build(R"(<Sleep msec="100"/>)");
  EXPECT_EQ(tree.tickOnce(), kRunning);
  h.setMs(99);
  EXPECT_EQ(tree.tickOnce(), kRunning);
  h.clock.advance(std::chrono::nanoseconds(999'999));  // 99.999999 ms
  EXPECT_EQ(tree.tickOnce(), kRunning);
  h.setMs(100);
  EXPECT_EQ(tree.tickOnce(), kSuccess);
}

TEST_F(LeavesTest, SleepCountsFromItsFirstTick) {
  h.setMs(1000);
  auto tree = h.build(R"(<Sleep msec="{ms}"/>)");
  tree.blackboard().set("ms", 20);
  EXPECT_EQ(tree.tickOnce(), kRunning);
  h.setMs(1019);
  EXPECT_EQ(tree.tickOnce(), kRunning);
  h.setMs(1020);
  EXPECT_EQ(tree.tickOnce(), kSuccess);
}

TEST_F(LeavesTest, SleepZeroSucceedsAtOnce) {
  auto tree = h.build(R"(<Sleep msec="0"/>)");
  EXPECT_EQ(tree.tickOnce(), kSuccess);
}

TEST_F(LeavesTest, HaltedSleepStartsOver) {
  auto tree = h.build(R"(<Sleep msec="100"/>)");
  EXPECT_EQ(tree.tickOnce(), kRunning);
  h.setMs(50);
  tree.haltTree();
  EXPECT_EQ(tree.root().status(), NodeStatus::Idle);
  h.setMs(60);
  EXPECT_EQ(tree.tickOnce(), kRunning);
  h.setMs(159);
  EXPECT_EQ(tree.tickOnce(), kRunning);
  h.setMs(160);
  EXPECT_EQ(tree.tickOnce(), kSuccess);
}

TEST_F(LeavesTest, NegativeSleepIsALoadError) {
  try {
    h.build(R"(<Sleep name="nap" msec="-5"/>)");
    FAIL() << "expected LoadError";
  } catch (const LoadError& e) {
    EXPECT_NE(std::string(e.what()).find("port 'msec' of 'Sleep': must not be negative, not -5"), std::string::npos)
        << e.what();
  }
}

TEST_F(LeavesTest, NegativeSleepFromTheBlackboardThrowsWithTheValue) {
  auto blackboard = Blackboard::create();
  blackboard->set("wait", -5);
  auto tree = h.build(R"(<Sleep name="nap" msec="{wait}"/>)", blackboard);
  const NodeError e = tickError(tree);
  EXPECT_EQ(e.path(), "Main/nap");
  EXPECT_NE(std::string(e.what()).find("msec must not be negative, not -5"), std::string::npos) << e.what();
}

TEST_F(LeavesTest, SetBlackboardWritesALiteral) {
  auto tree = h.build(R"(<SetBlackboard value="42" output_key="answer"/>)");
  EXPECT_EQ(tree.tickOnce(), kSuccess);
  EXPECT_EQ(tree.blackboard().get<std::string>("answer"), "42");
  EXPECT_EQ(tree.blackboard().get<int>("answer"), 42);
}

TEST_F(LeavesTest, SetBlackboardCopiesAnEntryKeepingItsType) {
  auto tree = h.build(R"(<SetBlackboard value="{src}" output_key="{dst}"/>)");
  tree.blackboard().set("src", Vector3{1.0, -2.0, 0.5});
  EXPECT_EQ(tree.tickOnce(), kSuccess);
  const Entry* dst = tree.blackboard().getEntry("dst");
  ASSERT_NE(dst, nullptr);
  const std::any v = dst->getAny();
  ASSERT_NE(std::any_cast<Vector3>(&v), nullptr);
  EXPECT_EQ(std::any_cast<Vector3>(v), (Vector3{1.0, -2.0, 0.5}));
}

TEST_F(LeavesTest, SetBlackboardOutputKeyWithAndWithoutBraces) {
  auto tree = h.build(R"(<Sequence>
      <SetBlackboard value="a" output_key="plain"/>
      <SetBlackboard value="b" output_key="{braced}"/>
    </Sequence>)");
  EXPECT_EQ(tree.tickOnce(), kSuccess);
  EXPECT_EQ(tree.blackboard().get<std::string>("plain"), "a");
  EXPECT_EQ(tree.blackboard().get<std::string>("braced"), "b");
  EXPECT_EQ(tree.blackboard().getEntry("{braced}"), nullptr);
}

TEST_F(LeavesTest, SetBlackboardFromAnUnsetEntryThrows) {
  auto tree = h.build(R"(<SetBlackboard value="{missing}" output_key="dst"/>)");
  const NodeError e = tickError(tree);
  EXPECT_EQ(e.path(), "Main/SetBlackboard");
  EXPECT_NE(std::string(e.what()).find("value {missing} has no value yet"), std::string::npos)
      << e.what();
}

TEST_F(LeavesTest, SetBlackboardIntoATypedEntryConvertsOrThrows) {
  auto ok = h.build(R"(<Sequence>
      <SetBlackboard value="25" output_key="ms"/><Sleep msec="{ms}"/>
    </Sequence>)");
  EXPECT_EQ(ok.tickOnce(), kRunning);
  EXPECT_EQ(ok.blackboard().getEntry("ms")->type().name, "int");
  EXPECT_EQ(ok.blackboard().get<int>("ms"), 25);
  auto bad = h.build(R"(<Sequence>
      <SetBlackboard value="soon" output_key="ms"/><Sleep msec="{ms}"/>
    </Sequence>)");
  const NodeError e = tickError(bad);
  EXPECT_EQ(e.path(), "Main/Sequence/SetBlackboard");
  EXPECT_NE(std::string(e.what()).find("output_key 'ms': 'soon' is not a valid int"),
            std::string::npos)
      << e.what();
}

TEST_F(LeavesTest, ScriptWritesTheBlackboard) {
  auto tree = h.build(R"(<Script code="x := 2; y := x * 3 + 1; s := 'a' .. 'b'"/>)");
  EXPECT_EQ(tree.tickOnce(), kSuccess);
  EXPECT_EQ(tree.blackboard().get<int>("y"), 7);
  EXPECT_EQ(tree.blackboard().get<std::string>("s"), "ab");
}

TEST_F(LeavesTest, ScriptConditionFollowsTheValueOfItsScript) {
  auto tree = h.build(R"(<ScriptCondition code="count >= 3"/>)");
  tree.blackboard().set("count", 2);
  EXPECT_EQ(tree.tickOnce(), kFailure);
  tree.blackboard().set("count", 3);
  EXPECT_EQ(tree.tickOnce(), kSuccess);
  EXPECT_EQ(tree.root().kind(), NodeKind::Condition);
}

TEST_F(LeavesTest, ScriptRuntimeErrorThrowsNodeErrorNamingTheNodePath) {
  auto tree = h.build(R"(<Sequence name="outer">
      <AlwaysSuccess/><Script name="calc" code="y := missing + 1"/>
    </Sequence>)");
  const NodeError e = tickError(tree);
  EXPECT_EQ(e.path(), "Main/outer/calc");
  const std::string what = e.what();
  EXPECT_NE(what.find("Main/outer/calc"), std::string::npos) << what;
  EXPECT_NE(what.find("variable 'missing' does not exist"), std::string::npos) << what;
}

TEST_F(LeavesTest, AThrowingNodeHaltsTheRestOfTheTree) {
  auto tree = h.build(R"(<Parallel>
      <Async name="busy" running_ticks="9"/><Script code="1 / 0"/>
    </Parallel>)");
  const NodeError e = tickError(tree);
  EXPECT_NE(std::string(e.what()).find("division by zero"), std::string::npos) << e.what();
  EXPECT_EQ(h.rec.halts("busy"), 1);
  for (TreeNode* n : tree.nodes()) EXPECT_EQ(n->status(), NodeStatus::Idle) << n->path();
}

TEST_F(LeavesTest, HookRuntimeErrorNamesTheNodeCarryingTheHook) {
  auto tree = h.build(R"(<Sequence><Probe name="p" _skipIf="undefined_flag"/></Sequence>)");
  const NodeError e = tickError(tree);
  EXPECT_EQ(e.path(), "Main/Sequence/p");
  EXPECT_NE(std::string(e.what()).find("undefined_flag"), std::string::npos) << e.what();
}

// ---- pre-conditions ----

TEST_F(LeavesTest, SkipIfSkipsWithoutTicking) {
  auto tree = h.build(R"(<Probe name="p" _skipIf="skip"/>)");
  tree.blackboard().set("skip", true);
  EXPECT_EQ(tree.tickOnce(), kSkipped);
  EXPECT_EQ(h.rec.ticks("p"), 0);
  tree.blackboard().set("skip", false);
  EXPECT_EQ(tree.tickOnce(), kSuccess);
  EXPECT_EQ(h.rec.ticks("p"), 1);
}

TEST_F(LeavesTest, SuccessIfAndFailureIfReplaceTheTick) {
  auto tree = h.build(R"(<Probe name="p" result="FAILURE" _successIf="s" _failureIf="f"/>)");
  auto& bb = tree.blackboard();
  bb.set("s", true);
  bb.set("f", false);
  EXPECT_EQ(tree.tickOnce(), kSuccess);
  bb.set("f", true);  // _failureIf is checked first
  EXPECT_EQ(tree.tickOnce(), kFailure);
  EXPECT_EQ(h.rec.ticks("p"), 0);
  bb.set("s", false);
  bb.set("f", false);
  EXPECT_EQ(tree.tickOnce(), kFailure);  // the node's own result
  EXPECT_EQ(h.rec.ticks("p"), 1);
}

TEST_F(LeavesTest, PreconditionsAreNotCheckedWhileTheNodeRuns) {
  auto tree = h.build(R"(<Async name="a" running_ticks="2" _failureIf="stop"/>)");
  tree.blackboard().set("stop", false);
  EXPECT_EQ(tree.tickOnce(), kRunning);
  tree.blackboard().set("stop", true);
  EXPECT_EQ(tree.tickOnce(), kRunning);
  EXPECT_EQ(tree.tickOnce(), kSuccess);
  EXPECT_EQ(h.rec.halts("a"), 0);
}

TEST_F(LeavesTest, WhileHaltsARunningNodeWhenItTurnsFalse) {
  auto tree = h.build(R"(<Async name="a" running_ticks="9" _while="go"/>)");
  tree.blackboard().set("go", true);
  EXPECT_EQ(tree.tickOnce(), kRunning);
  EXPECT_EQ(tree.tickOnce(), kRunning);
  tree.blackboard().set("go", false);
  EXPECT_EQ(tree.tickOnce(), kSkipped);
  EXPECT_EQ(h.rec.halts("a"), 1);
  EXPECT_EQ(h.rec.ticks("a"), 2);
  EXPECT_EQ(tree.tickOnce(), kSkipped);  // false before it starts: skipped, not ticked
  EXPECT_EQ(h.rec.ticks("a"), 2);
  EXPECT_EQ(h.rec.halts("a"), 1);
}

// ---- post-conditions ----

TEST_F(LeavesTest, OnSuccessOnFailureAndPostRunAfterTheMatchingResult) {
  auto tree = h.build(R"(<Probe name="p" result="{r}"
      _onSuccess="ok += 1" _onFailure="ko += 1" _post="post += 1"/>)");
  auto& bb = tree.blackboard();
  bb.set("ok", 0);
  bb.set("ko", 0);
  bb.set("post", 0);
  bb.set("r", std::string("SUCCESS"));
  EXPECT_EQ(tree.tickOnce(), kSuccess);
  bb.set("r", std::string("FAILURE"));
  EXPECT_EQ(tree.tickOnce(), kFailure);
  EXPECT_EQ(tree.tickOnce(), kFailure);
  EXPECT_EQ(bb.get<int>("ok"), 1);
  EXPECT_EQ(bb.get<int>("ko"), 2);
  EXPECT_EQ(bb.get<int>("post"), 3);
}

TEST_F(LeavesTest, PostConditionsDoNotRunWhileRunningOrWhenSkipped) {
  auto tree = h.build(R"(<Async name="a" _skipIf="skip" _post="post += 1" _onSuccess="ok += 1"/>)");
  auto& bb = tree.blackboard();
  bb.set("post", 0);
  bb.set("ok", 0);
  bb.set("skip", true);
  EXPECT_EQ(tree.tickOnce(), kSkipped);
  bb.set("skip", false);
  EXPECT_EQ(tree.tickOnce(), kRunning);
  EXPECT_EQ(bb.get<int>("post"), 0);
  EXPECT_EQ(tree.tickOnce(), kSuccess);
  EXPECT_EQ(bb.get<int>("post"), 1);
  EXPECT_EQ(bb.get<int>("ok"), 1);
}

TEST_F(LeavesTest, OnHaltedRunsOnlyWhenARunningNodeIsHalted) {
  auto tree = h.build(R"(<Sequence>
      <Async name="done" running_ticks="0" _onHalted="h1 += 1"/>
      <Async name="busy" running_ticks="9" _onHalted="h2 += 1" _post="post := 1"/>
    </Sequence>)");
  auto& bb = tree.blackboard();
  bb.set("h1", 0);
  bb.set("h2", 0);
  EXPECT_EQ(tree.tickOnce(), kRunning);
  tree.haltTree();
  EXPECT_EQ(bb.get<int>("h1"), 0);
  EXPECT_EQ(bb.get<int>("h2"), 1);
  EXPECT_EQ(bb.getEntry("post"), nullptr);  // halting is not completing
  tree.haltTree();
  EXPECT_EQ(bb.get<int>("h2"), 1);
}

TEST_F(LeavesTest, OnHaltedRunsWhenWhileStopsTheNode) {
  auto tree =
      h.build(R"(<Async name="a" running_ticks="9" _while="go" _onHalted="halted := true"/>)");
  tree.blackboard().set("go", true);
  EXPECT_EQ(tree.tickOnce(), kRunning);
  tree.blackboard().set("go", false);
  EXPECT_EQ(tree.tickOnce(), kSkipped);
  EXPECT_EQ(tree.blackboard().get<bool>("halted"), true);
}

TEST_F(LeavesTest, ForcedResultsRunTheMatchingPostConditions) {
  auto tree =
      h.build(R"(<AlwaysFailure _successIf="true" _onSuccess="ok := 1" _onFailure="ko := 1"/>)");
  EXPECT_EQ(tree.tickOnce(), kSuccess);
  EXPECT_EQ(tree.blackboard().get<int>("ok"), 1);
  EXPECT_EQ(tree.blackboard().getEntry("ko"), nullptr);
}

}  // namespace
}  // namespace laserbt::bt
