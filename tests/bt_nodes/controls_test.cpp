// Control nodes: Sequence family, Fallback family, Parallel, IfThenElse, WhileDoElse, SwitchN,
// halting and SKIPPED children.

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "bt_nodes/tree.h"
#include "tests/bt_nodes/bt_test_support.h"

namespace laserbt::bt {
namespace {

using testing::Harness;
using Names = std::vector<std::string>;
constexpr auto kRunning = NodeStatus::Running;
constexpr auto kSuccess = NodeStatus::Success;
constexpr auto kFailure = NodeStatus::Failure;
constexpr auto kSkipped = NodeStatus::Skipped;

class ControlsTest : public ::testing::Test {
 protected:
  Harness h;
};

// ---- Sequence family ----

TEST_F(ControlsTest, SequenceSucceedsWhenAllChildrenSucceed) {
  auto tree =
      h.build(R"(<Sequence><Probe name="a"/><Probe name="b"/><Probe name="c"/></Sequence>)");
  EXPECT_EQ(tree.tickOnce(), kSuccess);
  EXPECT_EQ(h.rec.order, (Names{"a", "b", "c"}));
}

TEST_F(ControlsTest, SequenceStopsAtFirstFailureAndRestartsFromTheFirstChild) {
  auto tree = h.build(
      R"(<Sequence><Probe name="a"/><Probe name="b" result="FAILURE"/><Probe name="c"/></Sequence>)");
  EXPECT_EQ(tree.tickOnce(), kFailure);
  EXPECT_EQ(tree.tickOnce(), kFailure);
  EXPECT_EQ(h.rec.order, (Names{"a", "b", "a", "b"}));
  EXPECT_EQ(h.rec.ticks("c"), 0);
}

TEST_F(ControlsTest, SequenceResumesAtTheRunningChild) {
  auto tree =
      h.build(R"(<Sequence><Probe name="a"/><Async name="b"/><Probe name="c"/></Sequence>)");
  EXPECT_EQ(tree.tickOnce(), kRunning);
  EXPECT_EQ(tree.tickOnce(), kSuccess);
  EXPECT_EQ(h.rec.order, (Names{"a", "b", "b", "c"}));
  // Every child is IDLE again once the sequence completed.
  for (TreeNode* n : tree.nodes()) {
    if (n != &tree.root()) {
      EXPECT_EQ(n->status(), NodeStatus::Idle) << n->path();
    }
  }
}

TEST_F(ControlsTest, SequenceWithMemoryRetriesOnlyTheFailedChild) {
  auto tree = h.build(R"(<SequenceWithMemory>
      <Probe name="a"/><Probe name="b" result="{r}"/><Probe name="c"/>
    </SequenceWithMemory>)");
  tree.blackboard().set("r", std::string("FAILURE"));
  EXPECT_EQ(tree.tickOnce(), kFailure);
  tree.blackboard().set("r", std::string("SUCCESS"));
  EXPECT_EQ(tree.tickOnce(), kSuccess);
  EXPECT_EQ(h.rec.order, (Names{"a", "b", "b", "c"}));
  // After a full success it starts from the first child again.
  EXPECT_EQ(tree.tickOnce(), kSuccess);
  EXPECT_EQ(h.rec.ticks("a"), 2);
}

TEST_F(ControlsTest, ReactiveSequenceRechecksEarlierChildrenEveryTick) {
  auto tree = h.build(R"(<ReactiveSequence>
      <Probe name="cond"/><Async name="work" running_ticks="2"/>
    </ReactiveSequence>)");
  EXPECT_EQ(tree.tickOnce(), kRunning);
  EXPECT_EQ(tree.tickOnce(), kRunning);
  EXPECT_EQ(tree.tickOnce(), kSuccess);
  EXPECT_EQ(h.rec.ticks("cond"), 3);
  EXPECT_EQ(h.rec.starts("work"), 1);
  EXPECT_EQ(h.rec.halts("work"), 0);
}

TEST_F(ControlsTest, ReactiveSequenceHaltsTheRunningChildWhenAConditionFails) {
  auto tree = h.build(R"(<ReactiveSequence>
      <ScriptCondition code="ok"/><Async name="work" running_ticks="5"/>
    </ReactiveSequence>)");
  tree.blackboard().set("ok", true);
  EXPECT_EQ(tree.tickOnce(), kRunning);
  EXPECT_EQ(tree.tickOnce(), kRunning);
  tree.blackboard().set("ok", false);
  EXPECT_EQ(tree.tickOnce(), kFailure);
  EXPECT_EQ(h.rec.halts("work"), 1);
  EXPECT_EQ(h.rec.ticks("work"), 2);
  EXPECT_EQ(tree.findNode("Main/ReactiveSequence/work")->status(), NodeStatus::Idle);
}

TEST_F(ControlsTest, ReactiveSequenceHaltsALaterRunningChildWhenAnEarlierOneRunsAgain) {
  auto tree = h.build(R"(<ReactiveSequence>
      <Async name="first" running_ticks="1"/><Async name="second" running_ticks="5"/>
    </ReactiveSequence>)");
  EXPECT_EQ(tree.tickOnce(), kRunning);  // first RUNNING
  EXPECT_EQ(tree.tickOnce(), kRunning);  // first SUCCESS, second RUNNING
  EXPECT_EQ(h.rec.starts("second"), 1);
  EXPECT_EQ(tree.tickOnce(), kRunning);  // first restarts and is RUNNING: second is halted
  EXPECT_EQ(h.rec.starts("first"), 2);
  EXPECT_EQ(h.rec.halts("second"), 1);
}

// ---- Fallback family ----

TEST_F(ControlsTest, FallbackStopsAtFirstSuccess) {
  auto tree = h.build(R"(<Fallback>
      <Probe name="a" result="FAILURE"/><Probe name="b"/><Probe name="c"/>
    </Fallback>)");
  EXPECT_EQ(tree.tickOnce(), kSuccess);
  EXPECT_EQ(h.rec.order, (Names{"a", "b"}));
}

TEST_F(ControlsTest, FallbackFailsWhenAllChildrenFail) {
  auto tree = h.build(R"(<Fallback>
      <Probe name="a" result="FAILURE"/><Async name="b" result="FAILURE"/>
    </Fallback>)");
  EXPECT_EQ(tree.tickOnce(), kRunning);
  EXPECT_EQ(tree.tickOnce(), kFailure);
  EXPECT_EQ(h.rec.order, (Names{"a", "b", "b"}));
}

TEST_F(ControlsTest, ReactiveFallbackHaltsTheRunningChildWhenAConditionSucceeds) {
  auto tree = h.build(R"(<ReactiveFallback>
      <ScriptCondition code="done"/><Async name="work" running_ticks="5"/>
    </ReactiveFallback>)");
  tree.blackboard().set("done", false);
  EXPECT_EQ(tree.tickOnce(), kRunning);
  EXPECT_EQ(tree.tickOnce(), kRunning);
  tree.blackboard().set("done", true);
  EXPECT_EQ(tree.tickOnce(), kSuccess);
  EXPECT_EQ(h.rec.halts("work"), 1);
  EXPECT_EQ(h.rec.starts("work"), 1);
}

// ---- Parallel ----

TEST_F(ControlsTest, ParallelSucceedsWhenSuccessCountIsReached) {
  auto tree = h.build(R"(<Parallel success_count="2" failure_count="2">
      <Async name="slow"/><Probe name="ok"/><Probe name="bad" result="FAILURE"/>
    </Parallel>)");
  EXPECT_EQ(tree.tickOnce(), kRunning);
  EXPECT_EQ(tree.tickOnce(), kSuccess);
  // Completed children are not ticked again while the parallel runs.
  EXPECT_EQ(h.rec.ticks("ok"), 1);
  EXPECT_EQ(h.rec.ticks("bad"), 1);
  EXPECT_EQ(h.rec.ticks("slow"), 2);
}

TEST_F(ControlsTest, ParallelDefaultsNeedAllSuccessesAndFailOnTheFirstFailure) {
  auto tree = h.build(R"(<Parallel>
      <Async name="slow" running_ticks="5"/><Probe name="bad" result="FAILURE"/>
    </Parallel>)");
  EXPECT_EQ(tree.tickOnce(), kFailure);
  EXPECT_EQ(h.rec.halts("slow"), 1);  // the still running child is halted
  auto all =
      h.build(R"(<Parallel><Async name="x"/><Async name="y" running_ticks="2"/></Parallel>)");
  EXPECT_EQ(all.tickOnce(), kRunning);
  EXPECT_EQ(all.tickOnce(), kRunning);  // x done, y still running
  EXPECT_EQ(all.tickOnce(), kSuccess);
}

TEST_F(ControlsTest, ParallelNegativeCountsCountFromTheNumberOfChildren) {
  // 3 children: success_count -2 means 2, failure_count -1 means 3.
  auto tree = h.build(R"(<Parallel success_count="-2" failure_count="-1">
      <Probe name="a" result="FAILURE"/><Async name="b"/><Async name="c" running_ticks="2"/>
    </Parallel>)");
  EXPECT_EQ(tree.tickOnce(), kRunning);
  EXPECT_EQ(tree.tickOnce(), kRunning);  // b succeeded: 1 of 2
  EXPECT_EQ(tree.tickOnce(), kSuccess);  // c succeeded: 2 of 2, the failure did not matter
  auto fails = h.build(R"(<Parallel success_count="1" failure_count="-1">
      <Probe name="f1" result="FAILURE"/><Probe name="f2" result="FAILURE"/>
      <Async name="f3" result="FAILURE"/>
    </Parallel>)");
  EXPECT_EQ(fails.tickOnce(), kRunning);  // two failures of the three needed
  EXPECT_EQ(fails.tickOnce(), kFailure);
}

TEST_F(ControlsTest, ParallelFailsAsSoonAsSuccessBecomesImpossible) {
  auto tree = h.build(R"(<Parallel success_count="2" failure_count="3">
      <Probe name="a" result="FAILURE"/><Probe name="b" result="FAILURE"/>
      <Async name="c" running_ticks="5"/>
    </Parallel>)");
  EXPECT_EQ(tree.tickOnce(), kFailure);
  EXPECT_EQ(h.rec.halts("c"), 1);
}

TEST_F(ControlsTest, ParallelCountLargerThanTheChildrenIsALoadError) {
  try {
    h.build(R"(<Parallel success_count="5"><Probe name="a"/><Probe name="b"/></Parallel>)");
    FAIL() << "expected LoadError";
  } catch (const LoadError& e) {
    EXPECT_NE(std::string(e.what()).find("'Parallel': success_count = 5 does not fit 2 children"),
              std::string::npos)
        << e.what();
  }
  try {
    h.build(R"(<Parallel failure_count="-4"><Probe name="c"/><Probe name="d"/></Parallel>)");
    FAIL() << "expected LoadError";
  } catch (const LoadError& e) {
    EXPECT_NE(std::string(e.what()).find("failure_count = -4 does not fit 2 children"), std::string::npos)
        << e.what();
  }
}

// A count that comes from the blackboard can only be checked when the node runs.
TEST_F(ControlsTest, ParallelCountFromTheBlackboardThrowsWithTheValues) {
  auto blackboard = Blackboard::create();
  blackboard->set("n", 5);
  auto tree = h.build(R"(<Parallel success_count="{n}"><Probe name="a"/><Probe name="b"/></Parallel>)",
                      blackboard);
  try {
    tree.tickOnce();
    FAIL() << "expected NodeError";
  } catch (const NodeError& e) {
    EXPECT_EQ(e.path(), "Main/Parallel");
    EXPECT_NE(std::string(e.what()).find("success_count = 5 does not fit 2 children"), std::string::npos)
        << e.what();
  }
}

// ---- IfThenElse / WhileDoElse ----

TEST_F(ControlsTest, IfThenElseRunsThenOrElseBranch) {
  auto tree = h.build(R"(<IfThenElse>
      <Probe name="if" result="{c}"/><Probe name="then"/><Probe name="else"/>
    </IfThenElse>)");
  tree.blackboard().set("c", std::string("SUCCESS"));
  EXPECT_EQ(tree.tickOnce(), kSuccess);
  tree.blackboard().set("c", std::string("FAILURE"));
  EXPECT_EQ(tree.tickOnce(), kSuccess);
  EXPECT_EQ(h.rec.order, (Names{"if", "then", "if", "else"}));
}

TEST_F(ControlsTest, IfThenElseWithoutElseFailsWhenTheConditionFails) {
  auto tree = h.build(R"(<IfThenElse>
      <Probe name="if" result="FAILURE"/><Probe name="then"/>
    </IfThenElse>)");
  EXPECT_EQ(tree.tickOnce(), kFailure);
  EXPECT_EQ(h.rec.ticks("then"), 0);
}

TEST_F(ControlsTest, IfThenElseTicksTheConditionOncePerRun) {
  auto tree = h.build(R"(<IfThenElse>
      <Probe name="if" result="{c}"/><Async name="then" running_ticks="2"/><Probe name="else"/>
    </IfThenElse>)");
  tree.blackboard().set("c", std::string("SUCCESS"));
  EXPECT_EQ(tree.tickOnce(), kRunning);
  tree.blackboard().set("c", std::string("FAILURE"));  // too late: the branch is chosen
  EXPECT_EQ(tree.tickOnce(), kRunning);
  EXPECT_EQ(tree.tickOnce(), kSuccess);
  EXPECT_EQ(h.rec.ticks("if"), 1);
  EXPECT_EQ(h.rec.ticks("else"), 0);
  EXPECT_EQ(h.rec.halts("then"), 0);
}

TEST_F(ControlsTest, WhileDoElseHaltsTheRunningBranchWhenTheConditionChanges) {
  auto tree = h.build(R"(<WhileDoElse>
      <Probe name="while" result="{c}"/>
      <Async name="do" running_ticks="5"/><Async name="else" running_ticks="5"/>
    </WhileDoElse>)");
  tree.blackboard().set("c", std::string("SUCCESS"));
  EXPECT_EQ(tree.tickOnce(), kRunning);
  EXPECT_EQ(tree.tickOnce(), kRunning);
  tree.blackboard().set("c", std::string("FAILURE"));
  EXPECT_EQ(tree.tickOnce(), kRunning);
  EXPECT_EQ(h.rec.halts("do"), 1);
  EXPECT_EQ(h.rec.starts("else"), 1);
  tree.blackboard().set("c", std::string("SUCCESS"));
  EXPECT_EQ(tree.tickOnce(), kRunning);
  EXPECT_EQ(h.rec.halts("else"), 1);
  EXPECT_EQ(h.rec.starts("do"), 2);
  EXPECT_EQ(h.rec.ticks("while"), 4);
}

TEST_F(ControlsTest, WhileDoElseWithoutElseFailsAndHaltsTheDoBranch) {
  auto tree = h.build(R"(<WhileDoElse>
      <Probe name="while" result="{c}"/><Async name="do" running_ticks="5"/>
    </WhileDoElse>)");
  tree.blackboard().set("c", std::string("SUCCESS"));
  EXPECT_EQ(tree.tickOnce(), kRunning);
  tree.blackboard().set("c", std::string("FAILURE"));
  EXPECT_EQ(tree.tickOnce(), kFailure);
  EXPECT_EQ(h.rec.halts("do"), 1);
}

// ---- SwitchN ----

// Switch<n> with cases "c1".."c<n>" and children "b1".."b<n>" plus "default".
std::string switchTree(int n) {
  std::string xml = "<Switch" + std::to_string(n) + " variable=\"{var}\"";
  for (int i = 1; i <= n; ++i)
    xml += " case_" + std::to_string(i) + "=\"c" + std::to_string(i) + "\"";
  xml += ">";
  for (int i = 1; i <= n; ++i) xml += "<Probe name=\"b" + std::to_string(i) + "\"/>";
  xml += "<Probe name=\"default\"/></Switch" + std::to_string(n) + ">";
  return xml;
}

TEST_F(ControlsTest, SwitchNRunsTheMatchingCaseOrTheDefault) {
  for (int n = 2; n <= 6; ++n) {
    SCOPED_TRACE("Switch" + std::to_string(n));
    testing::Recorder& rec = h.rec;
    auto tree = h.build(switchTree(n));
    for (int i = 1; i <= n; ++i) {
      rec.order.clear();
      tree.blackboard().set("var", "c" + std::to_string(i));
      EXPECT_EQ(tree.tickOnce(), kSuccess);
      EXPECT_EQ(rec.order, (Names{"b" + std::to_string(i)}));
    }
    rec.order.clear();
    tree.blackboard().set("var", std::string("nothing"));
    EXPECT_EQ(tree.tickOnce(), kSuccess);
    EXPECT_EQ(rec.order, (Names{"default"}));
  }
}

TEST_F(ControlsTest, SwitchComparesNumbersNumericallyAndTextExactly) {
  auto tree = h.build(R"(<Switch3 variable="{var}" case_1="3.0" case_2="left" case_3="-1">
      <Probe name="three"/><Probe name="left"/><Probe name="minus"/><Probe name="default"/>
    </Switch3>)");
  const auto pick = [&](auto value) {
    h.rec.order.clear();
    tree.blackboard().set("var", value);
    EXPECT_EQ(tree.tickOnce(), kSuccess);
    return h.rec.order.empty() ? std::string() : h.rec.order.front();
  };
  EXPECT_EQ(pick(std::string("3")), "three");
  EXPECT_EQ(pick(3), "three");  // an int entry matches the numeric case
  EXPECT_EQ(pick(3.0), "three");
  EXPECT_EQ(pick(std::string("left")), "left");
  EXPECT_EQ(pick(std::string("Left")), "default");  // text is case-sensitive
  EXPECT_EQ(pick(std::string("-1.0")), "minus");
  EXPECT_EQ(pick(std::string("3.5")), "default");
}

TEST_F(ControlsTest, SwitchWithUnsetVariableRunsTheDefault) {
  auto tree = h.build(R"(<Switch2 variable="{never_set}" case_1="a" case_2="b">
      <Probe name="a"/><Probe name="b"/><Probe name="default"/>
    </Switch2>)");
  EXPECT_EQ(tree.tickOnce(), kSuccess);
  EXPECT_EQ(h.rec.order, (Names{"default"}));
}

TEST_F(ControlsTest, SwitchHaltsTheOldBranchWhenTheVariableChanges) {
  auto tree = h.build(R"(<Switch2 variable="{var}" case_1="left" case_2="right">
      <Async name="l" running_ticks="5"/><Async name="r" running_ticks="5"/>
      <Async name="d" running_ticks="5"/>
    </Switch2>)");
  tree.blackboard().set("var", std::string("left"));
  EXPECT_EQ(tree.tickOnce(), kRunning);
  EXPECT_EQ(tree.tickOnce(), kRunning);
  tree.blackboard().set("var", std::string("right"));
  EXPECT_EQ(tree.tickOnce(), kRunning);
  EXPECT_EQ(h.rec.halts("l"), 1);
  EXPECT_EQ(h.rec.starts("r"), 1);
  EXPECT_EQ(tree.findNode("Main/Switch2/l")->status(), NodeStatus::Idle);
  tree.blackboard().set("var", std::string("elsewhere"));
  EXPECT_EQ(tree.tickOnce(), kRunning);
  EXPECT_EQ(h.rec.halts("r"), 1);
  EXPECT_EQ(h.rec.starts("d"), 1);
  // The same case again keeps the branch running.
  EXPECT_EQ(tree.tickOnce(), kRunning);
  EXPECT_EQ(h.rec.starts("d"), 1);
  EXPECT_EQ(h.rec.halts("d"), 0);
}

// ---- Halting ----

TEST_F(ControlsTest, HaltTreeHaltsEveryRunningNodeExactlyOnce) {
  auto tree = h.build(R"(<Parallel>
      <Async name="a" running_ticks="9"/>
      <Sequence><Probe name="p"/><Async name="b" running_ticks="9"/></Sequence>
      <ReactiveSequence><ScriptCondition code="true"/><Async name="c" running_ticks="9"/></ReactiveSequence>
      <Inverter><Async name="d" running_ticks="9"/></Inverter>
      <Fallback><Probe name="q" result="FAILURE"/><Async name="e" running_ticks="9"/></Fallback>
      <Timeout msec="1000"><Async name="f" running_ticks="9"/></Timeout>
    </Parallel>)");
  EXPECT_EQ(tree.tickOnce(), kRunning);
  tree.haltTree();
  for (const char* n : {"a", "b", "c", "d", "e", "f"}) EXPECT_EQ(h.rec.halts(n), 1) << n;
  for (TreeNode* n : tree.nodes()) EXPECT_EQ(n->status(), NodeStatus::Idle) << n->path();
  tree.haltTree();  // nothing runs any more: nothing is halted again
  for (const char* n : {"a", "b", "c", "d", "e", "f"}) EXPECT_EQ(h.rec.halts(n), 1) << n;
  // The tree runs again from the start.
  EXPECT_EQ(tree.tickOnce(), kRunning);
  EXPECT_EQ(h.rec.starts("a"), 2);
  EXPECT_EQ(h.rec.ticks("p"), 2);
}

TEST_F(ControlsTest, DestroyingATreeHaltsItsRunningNodes) {
  {
    auto tree = h.build(R"(<Sequence><Async name="a" running_ticks="9"/></Sequence>)");
    EXPECT_EQ(tree.tickOnce(), kRunning);
  }
  EXPECT_EQ(h.rec.halts("a"), 1);
}

TEST_F(ControlsTest, CompletedNodesAreNotHalted) {
  auto tree = h.build(R"(<Sequence>
      <Async name="done" running_ticks="0"/><Async name="busy" running_ticks="9"/>
    </Sequence>)");
  EXPECT_EQ(tree.tickOnce(), kRunning);
  tree.haltTree();
  EXPECT_EQ(h.rec.halts("done"), 0);
  EXPECT_EQ(h.rec.halts("busy"), 1);
}

// ---- SKIPPED children ----

TEST_F(ControlsTest, SkippedChildrenArePassedOver) {
  auto seq = h.build(R"(<Sequence>
      <Probe name="s" result="FAILURE" _skipIf="true"/><Probe name="a"/>
    </Sequence>)");
  EXPECT_EQ(seq.tickOnce(), kSuccess);
  auto fb = h.build(R"(<Fallback>
      <Probe name="t" _skipIf="true"/><Probe name="b" result="FAILURE"/>
    </Fallback>)");
  EXPECT_EQ(fb.tickOnce(), kFailure);
  EXPECT_EQ(h.rec.order, (Names{"a", "b"}));
}

TEST_F(ControlsTest, AControlWhoseChildrenAreAllSkippedIsSkipped) {
  const char* children = R"(<Probe name="x" _skipIf="true"/><Probe name="y" _skipIf="1 == 1"/>)";
  for (const char* control : {"Sequence", "SequenceWithMemory", "ReactiveSequence", "Fallback",
                              "ReactiveFallback", "Parallel"}) {
    SCOPED_TRACE(control);
    auto tree = h.build("<" + std::string(control) + ">" + children + "</" + control + ">");
    EXPECT_EQ(tree.tickOnce(), kSkipped);
  }
  EXPECT_EQ(h.rec.ticks("x"), 0);
  EXPECT_EQ(h.rec.ticks("y"), 0);
}

TEST_F(ControlsTest, ASkippedChildDoesNotMakeTheSequenceSkipped) {
  auto tree = h.build(R"(<Sequence>
      <Probe name="skip" _skipIf="true"/><Async name="a"/><Probe name="skip2" _skipIf="true"/>
    </Sequence>)");
  EXPECT_EQ(tree.tickOnce(), kRunning);
  EXPECT_EQ(tree.tickOnce(), kSuccess);
}

TEST_F(ControlsTest, IfThenElseWithASkippedConditionIsSkipped) {
  auto tree = h.build(R"(<IfThenElse>
      <Probe name="if" _skipIf="true"/><Probe name="then"/><Probe name="else"/>
    </IfThenElse>)");
  EXPECT_EQ(tree.tickOnce(), kSkipped);
  EXPECT_TRUE(h.rec.order.empty());
}

}  // namespace
}  // namespace laserbt::bt
