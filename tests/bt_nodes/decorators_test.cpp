// Decorator nodes: Inverter, ForceSuccess/ForceFailure, Repeat, RetryUntilSuccessful,
// KeepRunningUntilFailure, Timeout, Delay, RunOnce, Precondition. Time is simulated.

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

class DecoratorsTest : public ::testing::Test {
 protected:
  NodeStatus once(const std::string& body) {
    auto tree = h.build(body);
    return tree.tickOnce();
  }
  std::string errorOf(Tree& tree) {
    try {
      tree.tickOnce();
    } catch (const NodeError& e) {
      return e.what();
    }
    return "no error";
  }
  Harness h;
};

TEST_F(DecoratorsTest, InverterSwapsSuccessAndFailure) {
  EXPECT_EQ(once("<Inverter><AlwaysSuccess/></Inverter>"), kFailure);
  EXPECT_EQ(once("<Inverter><AlwaysFailure/></Inverter>"), kSuccess);
  EXPECT_EQ(once(R"(<Inverter><AlwaysFailure _skipIf="true"/></Inverter>)"), kSkipped);
  auto tree = h.build(R"(<Inverter><Async name="a"/></Inverter>)");
  EXPECT_EQ(tree.tickOnce(), kRunning);
  EXPECT_EQ(tree.tickOnce(), kFailure);
  EXPECT_EQ(tree.findNode("Main/Inverter/a")->status(), NodeStatus::Idle);
}

TEST_F(DecoratorsTest, ForceSuccessAndForceFailureOverrideCompletedResults) {
  EXPECT_EQ(once("<ForceSuccess><AlwaysFailure/></ForceSuccess>"), kSuccess);
  EXPECT_EQ(once("<ForceSuccess><AlwaysSuccess/></ForceSuccess>"), kSuccess);
  EXPECT_EQ(once("<ForceFailure><AlwaysSuccess/></ForceFailure>"), kFailure);
  EXPECT_EQ(once("<ForceFailure><AlwaysFailure/></ForceFailure>"), kFailure);
  auto tree = h.build(R"(<ForceFailure><Async name="a"/></ForceFailure>)");
  EXPECT_EQ(tree.tickOnce(), kRunning);  // RUNNING is passed through
  EXPECT_EQ(tree.tickOnce(), kFailure);
}

TEST_F(DecoratorsTest, RepeatRunsASynchronousChildAllCyclesInOneTick) {
  auto tree = h.build(R"(<Repeat num_cycles="3"><Probe name="p"/></Repeat>)");
  EXPECT_EQ(tree.tickOnce(), kSuccess);
  EXPECT_EQ(h.rec.ticks("p"), 3);
  EXPECT_EQ(tree.tickOnce(), kSuccess);  // the count starts again
  EXPECT_EQ(h.rec.ticks("p"), 6);
}

TEST_F(DecoratorsTest, RepeatStopsAtTheFirstFailure) {
  auto tree = h.build(R"(<Repeat num_cycles="5"><Probe name="p" result="FAILURE"/></Repeat>)");
  EXPECT_EQ(tree.tickOnce(), kFailure);
  EXPECT_EQ(h.rec.ticks("p"), 1);
}

TEST_F(DecoratorsTest, RepeatWithAnAsynchronousChildCountsCompletedCycles) {
  auto tree = h.build(R"(<Repeat num_cycles="2"><Async name="a"/></Repeat>)");
  EXPECT_EQ(tree.tickOnce(), kRunning);
  EXPECT_EQ(tree.tickOnce(), kRunning);  // first cycle done, second started in the same tick
  EXPECT_EQ(h.rec.starts("a"), 2);
  EXPECT_EQ(tree.tickOnce(), kSuccess);
  EXPECT_EQ(h.rec.starts("a"), 2);
}

TEST_F(DecoratorsTest, RepeatForeverReturnsRunningAfterEveryCycle) {
  auto tree = h.build(R"(<Repeat num_cycles="-1"><Probe name="p"/></Repeat>)");
  for (int i = 1; i <= 4; ++i) {
    EXPECT_EQ(tree.tickOnce(), kRunning);
    EXPECT_EQ(h.rec.ticks("p"), i);
  }
}

TEST_F(DecoratorsTest, RepeatZeroCyclesSucceedsWithoutTickingTheChild) {
  EXPECT_EQ(once(R"(<Repeat num_cycles="0"><Probe name="p"/></Repeat>)"), kSuccess);
  EXPECT_EQ(h.rec.ticks("p"), 0);
}

TEST_F(DecoratorsTest, RepeatWithACountBelowMinusOneIsALoadError) {
  try {
    h.build(R"(<Repeat num_cycles="-2"><Probe name="p"/></Repeat>)");
    FAIL() << "expected LoadError";
  } catch (const LoadError& e) {
    EXPECT_NE(std::string(e.what()).find("port 'num_cycles' of 'Repeat': must be -1 (for ever) or more, not -2"),
              std::string::npos)
        << e.what();
  }
}

TEST_F(DecoratorsTest, RepeatWithACountBelowMinusOneFromTheBlackboardThrows) {
  auto blackboard = Blackboard::create();
  blackboard->set("n", -2);
  auto tree = h.build(R"(<Repeat num_cycles="{n}"><Probe name="p"/></Repeat>)", blackboard);
  const std::string what = errorOf(tree);
  EXPECT_NE(what.find("Main/Repeat"), std::string::npos) << what;
  EXPECT_NE(what.find("num_cycles must be -1 or more, not -2"), std::string::npos) << what;
}

// n counts the attempts; the condition holds from the third attempt on.
constexpr const char* kRetryBody = R"(<Sequence>
  <Script code="n := 0"/>
  <RetryUntilSuccessful num_attempts="{attempts}">
    <Sequence><Script code="n += 1"/><ScriptCondition code="n >= 3"/></Sequence>
  </RetryUntilSuccessful>
</Sequence>)";

TEST_F(DecoratorsTest, RetryUntilSuccessfulRetriesWithinOneTick) {
  auto tree = h.build(kRetryBody);
  tree.blackboard().set("attempts", 5);
  EXPECT_EQ(tree.tickOnce(), kSuccess);
  EXPECT_EQ(tree.blackboard().get<int>("n"), 3);
}

TEST_F(DecoratorsTest, RetryUntilSuccessfulGivesUpAfterNumAttempts) {
  auto tree = h.build(kRetryBody);
  tree.blackboard().set("attempts", 2);
  EXPECT_EQ(tree.tickOnce(), kFailure);
  EXPECT_EQ(tree.blackboard().get<int>("n"), 2);
}

TEST_F(DecoratorsTest, RetryUntilSuccessfulForeverReturnsRunningAfterEachFailure) {
  auto tree = h.build(R"(<RetryUntilSuccessful num_attempts="-1">
      <Probe name="p" result="{r}"/>
    </RetryUntilSuccessful>)");
  tree.blackboard().set("r", std::string("FAILURE"));
  EXPECT_EQ(tree.tickOnce(), kRunning);
  EXPECT_EQ(tree.tickOnce(), kRunning);
  tree.blackboard().set("r", std::string("SUCCESS"));
  EXPECT_EQ(tree.tickOnce(), kSuccess);
  EXPECT_EQ(h.rec.ticks("p"), 3);
}

TEST_F(DecoratorsTest, KeepRunningUntilFailureRunsUntilTheChildFails) {
  auto tree = h.build(
      R"(<KeepRunningUntilFailure><Probe name="p" result="{r}"/></KeepRunningUntilFailure>)");
  tree.blackboard().set("r", std::string("SUCCESS"));
  EXPECT_EQ(tree.tickOnce(), kRunning);
  EXPECT_EQ(tree.tickOnce(), kRunning);
  tree.blackboard().set("r", std::string("FAILURE"));
  EXPECT_EQ(tree.tickOnce(), kFailure);
  EXPECT_EQ(h.rec.ticks("p"), 3);
}

TEST_F(DecoratorsTest, TimeoutHaltsTheChildExactlyAtMsec) {
  auto tree = h.build(R"(<Timeout msec="100"><Async name="a" running_ticks="1000"/></Timeout>)");
  EXPECT_EQ(tree.tickOnce(), kRunning);
  h.setMs(99);
  EXPECT_EQ(tree.tickOnce(), kRunning);
  EXPECT_EQ(h.rec.halts("a"), 0);
  h.setMs(100);
  EXPECT_EQ(tree.tickOnce(), kFailure);
  EXPECT_EQ(h.rec.halts("a"), 1);
  EXPECT_EQ(h.rec.ticks("a"), 2);  // not ticked at 100 ms
  EXPECT_EQ(tree.findNode("Main/Timeout/a")->status(), NodeStatus::Idle);
}

TEST_F(DecoratorsTest, TimeoutRearmsOnTheNextRun) {
  auto tree = h.build(R"(<Timeout msec="100"><Async name="a" running_ticks="1000"/></Timeout>)");
  EXPECT_EQ(tree.tickOnce(), kRunning);
  h.setMs(150);
  EXPECT_EQ(tree.tickOnce(), kFailure);
  h.setMs(160);
  EXPECT_EQ(tree.tickOnce(), kRunning);  // deadline 260 ms
  h.setMs(259);
  EXPECT_EQ(tree.tickOnce(), kRunning);
  h.setMs(260);
  EXPECT_EQ(tree.tickOnce(), kFailure);
  EXPECT_EQ(h.rec.halts("a"), 2);
}

TEST_F(DecoratorsTest, TimeoutPassesTheResultOfAChildThatFinishesInTime) {
  auto tree = h.build(R"(<Timeout msec="100"><Async name="a" result="FAILURE"/></Timeout>)");
  EXPECT_EQ(tree.tickOnce(), kRunning);
  h.setMs(99);
  EXPECT_EQ(tree.tickOnce(), kFailure);
  EXPECT_EQ(h.rec.halts("a"), 0);
  auto ok = h.build(R"(<Timeout msec="100"><Sleep msec="60"/></Timeout>)");
  h.setMs(1000);
  EXPECT_EQ(ok.tickOnce(), kRunning);
  h.setMs(1060);
  EXPECT_EQ(ok.tickOnce(), kSuccess);
}

TEST_F(DecoratorsTest, DelayWaitsBeforeTickingTheChild) {
  auto tree = h.build(R"(<Delay delay_msec="50"><Probe name="p"/></Delay>)");
  EXPECT_EQ(tree.tickOnce(), kRunning);
  h.setMs(49);
  EXPECT_EQ(tree.tickOnce(), kRunning);
  EXPECT_EQ(h.rec.ticks("p"), 0);
  h.setMs(50);
  EXPECT_EQ(tree.tickOnce(), kSuccess);
  EXPECT_EQ(h.rec.ticks("p"), 1);
  // The next run waits again.
  EXPECT_EQ(tree.tickOnce(), kRunning);
  h.setMs(99);
  EXPECT_EQ(tree.tickOnce(), kRunning);
  h.setMs(100);
  EXPECT_EQ(tree.tickOnce(), kSuccess);
  EXPECT_EQ(h.rec.ticks("p"), 2);
}

TEST_F(DecoratorsTest, DelayHaltedWhileWaitingStartsOverAndNeverTicksTheChild) {
  auto tree = h.build(R"(<Delay delay_msec="50"><Probe name="p"/></Delay>)");
  EXPECT_EQ(tree.tickOnce(), kRunning);
  h.setMs(40);
  tree.haltTree();
  EXPECT_EQ(tree.tickOnce(), kRunning);  // waits until 90 ms now
  h.setMs(89);
  EXPECT_EQ(tree.tickOnce(), kRunning);
  EXPECT_EQ(h.rec.ticks("p"), 0);
  h.setMs(90);
  EXPECT_EQ(tree.tickOnce(), kSuccess);
}

TEST_F(DecoratorsTest, DelayKeepsTickingARunningChildWithoutWaitingAgain) {
  auto tree = h.build(R"(<Delay delay_msec="10"><Async name="a" running_ticks="2"/></Delay>)");
  EXPECT_EQ(tree.tickOnce(), kRunning);
  h.setMs(10);
  EXPECT_EQ(tree.tickOnce(), kRunning);  // a started
  EXPECT_EQ(tree.tickOnce(), kRunning);
  EXPECT_EQ(tree.tickOnce(), kSuccess);
  EXPECT_EQ(h.rec.ticks("a"), 3);
}

TEST_F(DecoratorsTest, RunOnceThenSkip) {
  auto tree = h.build(R"(<Sequence>
      <RunOnce><Probe name="once"/></RunOnce><Probe name="always"/>
    </Sequence>)");
  EXPECT_EQ(tree.tickOnce(), kSuccess);
  EXPECT_EQ(tree.tickOnce(), kSuccess);
  EXPECT_EQ(tree.findNode("Main/Sequence/RunOnce")->status(), NodeStatus::Idle);
  EXPECT_EQ(h.rec.ticks("once"), 1);
  EXPECT_EQ(h.rec.ticks("always"), 2);
  auto alone = h.build(R"(<RunOnce then_skip="true"><Probe name="x"/></RunOnce>)");
  EXPECT_EQ(alone.tickOnce(), kSuccess);
  EXPECT_EQ(alone.tickOnce(), kSkipped);
}

TEST_F(DecoratorsTest, RunOnceWithoutSkipRepeatsTheFirstResult) {
  auto tree = h.build(R"(<RunOnce then_skip="false"><Probe name="p" result="{r}"/></RunOnce>)");
  tree.blackboard().set("r", std::string("FAILURE"));
  EXPECT_EQ(tree.tickOnce(), kFailure);
  tree.blackboard().set("r", std::string("SUCCESS"));
  EXPECT_EQ(tree.tickOnce(), kFailure);
  EXPECT_EQ(tree.tickOnce(), kFailure);
  EXPECT_EQ(h.rec.ticks("p"), 1);
}

TEST_F(DecoratorsTest, RunOnceWaitsForARunningChild) {
  auto tree = h.build(R"(<RunOnce then_skip="false"><Async name="a"/></RunOnce>)");
  EXPECT_EQ(tree.tickOnce(), kRunning);
  EXPECT_EQ(tree.tickOnce(), kSuccess);
  EXPECT_EQ(tree.tickOnce(), kSuccess);
  EXPECT_EQ(h.rec.starts("a"), 1);
}

TEST_F(DecoratorsTest, PreconditionRunsTheChildOnlyWhenTheScriptHolds) {
  auto tree = h.build(R"(<Precondition if="armed == 1"><Probe name="p"/></Precondition>)");
  tree.blackboard().set("armed", 0);
  EXPECT_EQ(tree.tickOnce(), kFailure);  // default else
  EXPECT_EQ(h.rec.ticks("p"), 0);
  tree.blackboard().set("armed", 1);
  EXPECT_EQ(tree.tickOnce(), kSuccess);
  EXPECT_EQ(h.rec.ticks("p"), 1);
}

TEST_F(DecoratorsTest, PreconditionElseGivesTheStatusWhenTheScriptFails) {
  for (const auto& [text, status] : {std::pair{"SUCCESS", kSuccess}, std::pair{"FAILURE", kFailure},
                                     std::pair{"SKIPPED", kSkipped}}) {
    SCOPED_TRACE(text);
    auto tree = h.build(std::string(R"(<Precondition if="false" else=")") + text +
                        R"("><Probe name="p"/></Precondition>)");
    EXPECT_EQ(tree.tickOnce(), status);
  }
  EXPECT_EQ(h.rec.ticks("p"), 0);
}

TEST_F(DecoratorsTest, PreconditionIsNotRecheckedWhileTheChildRuns) {
  auto tree =
      h.build(R"(<Precondition if="go"><Async name="a" running_ticks="2"/></Precondition>)");
  tree.blackboard().set("go", true);
  EXPECT_EQ(tree.tickOnce(), kRunning);
  tree.blackboard().set("go", false);
  EXPECT_EQ(tree.tickOnce(), kRunning);
  EXPECT_EQ(tree.tickOnce(), kSuccess);
  EXPECT_EQ(h.rec.halts("a"), 0);
  EXPECT_EQ(tree.tickOnce(), kFailure);  // a new run checks again
}

TEST_F(DecoratorsTest, PreconditionWithAnInvalidElseIsALoadError) {
  try {
    h.build(R"(<Precondition if="true" else="RUNNING"><Probe name="p"/></Precondition>)");
    FAIL() << "expected LoadError";
  } catch (const LoadError& e) {
    EXPECT_NE(std::string(e.what()).find("port 'else' of 'Precondition': must be SUCCESS, FAILURE or SKIPPED, "
                                         "not 'RUNNING'"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace laserbt::bt
