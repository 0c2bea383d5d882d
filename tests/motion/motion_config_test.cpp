#include "motion/motion_config.h"

#include <gtest/gtest.h>

#include <stdexcept>

#ifndef LASERBT_MOTION_TEST_DATA
#error "LASERBT_MOTION_TEST_DATA must be defined by the build"
#endif

namespace laserbt::motion {
namespace {

std::string errorOf(const std::string& xml) {
  try {
    parseMotionConfig(xml, "cfg.xml");
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "<no error>";
}

TEST(MotionConfig, LoadsAFileAndKeepsDefaultsElsewhere) {
  const MotionConfig c =
      loadMotionConfig(std::string(LASERBT_MOTION_TEST_DATA) + "/motion_config.xml");
  EXPECT_DOUBLE_EQ(c.collision.octree_padding, 0.02);
  EXPECT_FALSE(c.collision.self_collision);
  EXPECT_DOUBLE_EQ(c.collision.robot_padding, CollisionWorldParams{}.robot_padding);
  EXPECT_EQ(c.planner.planner, "BiTRRT");
  EXPECT_DOUBLE_EQ(c.planner.timeout, 0.5);
  EXPECT_EQ(c.planner.max_collision_checks, 5000u);
  EXPECT_FALSE(c.planner.try_direct_path);
  EXPECT_DOUBLE_EQ(c.planner.motion_resolution, PlannerParams{}.motion_resolution);
  EXPECT_DOUBLE_EQ(c.twist.watchdog_timeout, 0.25);
  EXPECT_DOUBLE_EQ(c.twist.singularity_slowdown_threshold, 30.0);
  EXPECT_DOUBLE_EQ(c.twist.singularity_halt_threshold, 60.0);
  EXPECT_DOUBLE_EQ(c.twist.joint_limit_margin, TwistControllerParams{}.joint_limit_margin);
}

TEST(MotionConfig, EmptyConfigIsAllDefaults) {
  const MotionConfig c = parseMotionConfig("<motion/>", "cfg.xml");
  EXPECT_EQ(c.planner.planner, "RRTConnect");
  EXPECT_DOUBLE_EQ(c.twist.watchdog_timeout, 0.1);
}

TEST(MotionConfig, ErrorsNameFileLineAndValue) {
  EXPECT_EQ(errorOf("<motion>\n  <planner timeout=\"soon\"/>\n</motion>"),
            "cfg.xml:2: <planner> timeout=\"soon\" is not a number");
  EXPECT_EQ(errorOf("<motion>\n\n  <twist watchdog=\"0.1\"/>\n</motion>"),
            "cfg.xml:3: unknown attribute 'watchdog' on <twist>");
  EXPECT_EQ(errorOf("<motion>\n  <servo/>\n</motion>"),
            "cfg.xml:2: unknown element <servo> (known: collision, planner, twist)");
  EXPECT_EQ(errorOf("<motion><collision self_collision=\"maybe\"/></motion>"),
            "cfg.xml:1: <collision> self_collision=\"maybe\" is not true or false");
  EXPECT_EQ(errorOf("<config/>"), "cfg.xml:1: the root element must be <motion>");
  const std::string malformed = errorOf("<motion>\n<planner>");
  EXPECT_EQ(malformed.rfind("cfg.xml:", 0), 0u) << malformed;
  EXPECT_NE(malformed.find(": XML error: "), std::string::npos) << malformed;
}

TEST(MotionConfig, UnreadableFile) {
  try {
    loadMotionConfig("/nonexistent/motion.xml");
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "/nonexistent/motion.xml:0: cannot read the motion config");
  }
}

}  // namespace
}  // namespace laserbt::motion
