// The C++ fixture: a tree on the simulated bench, the user scripted in code, assertions.

#include "apps/scenario/tree_fixture.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "apps/sim/sim_session.h"

namespace laserbt::apps::scenario {
namespace {

namespace fs = std::filesystem;
const fs::path kTrees = LASERBT_TREES_DIR;

FixtureOptions paperInterface() {
  FixtureOptions o;
  o.tree = kTrees / "laser_interface.xml";
  o.seed = 3;
  return o;
}

TEST(TreeFixture, JogsUpWhileTheSpotRestsOnZPlusAndStopsWhenItLeaves) {
  TreeFixture f(paperInterface());
  const Eigen::Vector3d before = f.toolPose().translation();
  f.press("z_plus", 3.0);  // 1 s dwell, then about 2 s of jog at 0.025 m/s
  const double rise = f.toolPose().translation().z() - before.z();
  EXPECT_GT(rise, 0.03);
  EXPECT_LT(rise, 0.08);
  EXPECT_TRUE(f.ran("z_plus"));
  EXPECT_FALSE(f.ran("x_plus"));
  EXPECT_FALSE(f.ran("go_to_target"));
  f.lookAway();
  const StepOutcome still = f.run(scenario::still(2.0, 0.3));
  EXPECT_TRUE(still.passed) << still.message;
}

TEST(TreeFixture, ReachesAPointedObjectAndRecordsTheMeasurement) {
  TreeFixture f(paperInterface());
  f.run(mark("m"));
  f.point("wooden_block", 3.6);
  f.lookAway();
  ScenarioStep near_block = within(near("wooden_block", 0.03), 15.0);
  near_block.since = "m";
  near_block.name = "block";
  const StepOutcome out = f.run(near_block);
  EXPECT_TRUE(out.passed) << out.message;
  ASSERT_EQ(f.measurements().size(), 2u);
  EXPECT_EQ(f.measurements()[0].name, "block.time");
  EXPECT_GT(f.measurements()[0].value, 3.6);  // at least the dwell
  EXPECT_EQ(f.measurements()[1].unit, "mm");
  EXPECT_TRUE(f.ran("PlanAndGo"));
}

TEST(TreeFixture, AFailedExpectationSaysWhatWasMeasured) {
  TreeFixture f(paperInterface());
  const StepOutcome out = f.run(gripperIs("holding", "bread"));
  EXPECT_FALSE(out.passed);
  EXPECT_EQ(out.message.rfind("opening ", 0), 0u) << out.message;
  EXPECT_NE(out.message.find("not holding"), std::string::npos) << out.message;
  const StepOutcome far = f.run(nearPoint({0.7, 0.3, 0.0}, 0.01));
  EXPECT_FALSE(far.passed);
  EXPECT_NE(far.message.find("m from (0.7, 0.3, 0)"), std::string::npos) << far.message;
}

TEST(TreeFixture, UnknownNodesAndMarksFailTheStepWithAMessage) {
  TreeFixture f(paperInterface());
  const StepOutcome node = f.run(neverRan("NoSuchNode"));
  EXPECT_FALSE(node.passed);
  EXPECT_EQ(node.message.rfind("no node of the tree matches 'NoSuchNode'; node IDs: ", 0), 0u)
      << node.message;
  ScenarioStep turned;
  turned.type = ScenarioStep::Type::kExpectTurned;
  turned.since = "nowhere";
  turned.min = 0.1;
  const StepOutcome m = f.run(turned);
  EXPECT_FALSE(m.passed);
  EXPECT_EQ(m.message, "no mark 'nowhere' was set before this step");
}

TEST(TreeFixture, StepsAfterTheTimeoutFail) {
  FixtureOptions o = paperInterface();
  o.timeout_s = 1.0;
  TreeFixture f(o);
  f.advance(2.0);
  const StepOutcome out = f.lookAway(1.0);
  EXPECT_FALSE(out.passed);
  EXPECT_EQ(out.message, "not run: the scenario's timeout of 1 s (simulated) was reached");
  EXPECT_LE(toSeconds(f.now()), 1.01);
}

TEST(TreeFixture, SameSeedSameRun) {
  auto run = [] {
    TreeFixture f(paperInterface());
    f.point("soft_ball", 3.6);
    f.lookAway(6.0);
    return f.toolPose().translation();
  };
  const Eigen::Vector3d a = run();
  const Eigen::Vector3d b = run();
  EXPECT_EQ(a, b);
}

}  // namespace
}  // namespace laserbt::apps::scenario
