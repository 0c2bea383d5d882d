// The example plugin's gripper through the Gripper interface, on a ManualClock.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>

#include "tests/drivers/drivers_test_support.h"

namespace laserbt::drivers {
namespace {

using std::chrono::milliseconds;

TEST(ExampleGripper, ClosesOnObjectAndHoldsWithEffort) {
  ManualClock clock;
  const auto g = testing::examplePlugin().createGripper(
      {{"max_opening", "0.08"}, {"speed", "0.1"}, {"object_width", "0.03"}}, clock);
  EXPECT_DOUBLE_EQ(g->info().max_opening, 0.08);
  EXPECT_DOUBLE_EQ(g->state().position, 0.08);
  ASSERT_EQ(g->close(0.6), CommandStatus::kAccepted);
  clock.advance(milliseconds(200));
  GripperState s = g->state();
  EXPECT_NEAR(s.position, 0.06, 1e-12);
  EXPECT_FALSE(s.holding);
  EXPECT_EQ(s.effort, 0.0);
  clock.advance(milliseconds(600));
  s = g->state();
  EXPECT_DOUBLE_EQ(s.position, 0.03);  // stopped on the object
  EXPECT_TRUE(s.holding);
  EXPECT_DOUBLE_EQ(s.effort, 0.6);
  EXPECT_EQ(s.stamp, milliseconds(800));
  ASSERT_EQ(g->open(), CommandStatus::kAccepted);
  clock.advance(milliseconds(100));
  s = g->state();
  EXPECT_FALSE(s.holding);
  EXPECT_NEAR(s.position, 0.04, 1e-12);
}

TEST(ExampleGripper, ClosesFullyWithoutObject) {
  ManualClock clock;
  const auto g = testing::examplePlugin().createGripper({}, clock);
  ASSERT_EQ(g->close(1.0), CommandStatus::kAccepted);
  clock.advance(std::chrono::seconds(5));
  const GripperState s = g->state();
  EXPECT_EQ(s.position, 0.0);
  EXPECT_FALSE(s.holding);
  EXPECT_FALSE(g->fault().active());
  EXPECT_EQ(g->clearFault(), CommandStatus::kAccepted);
}

TEST(ExampleGripper, RejectsEffortOutsideUnitRange) {
  ManualClock clock;
  const auto g = testing::examplePlugin().createGripper({}, clock);
  EXPECT_EQ(g->close(1.5), CommandStatus::kRejectedInvalid);
  EXPECT_EQ(g->close(-0.1), CommandStatus::kRejectedInvalid);
  EXPECT_EQ(g->close(NAN), CommandStatus::kRejectedInvalid);
  clock.advance(std::chrono::seconds(1));
  EXPECT_DOUBLE_EQ(g->state().position, 0.08);
  try {
    testing::examplePlugin().createGripper({{"object_width", "0.2"}}, clock);
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("object_width must be in [0, max_opening)"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace laserbt::drivers
