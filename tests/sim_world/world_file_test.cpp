#include "drivers/sim/world/world_file.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

namespace laserbt::drivers::sim::world {
namespace {

std::string errorOf(const std::string& xml, const std::string& base_dir = ".") {
  try {
    parseWorld(xml, "test.xml", base_dir);
  } catch (const WorldFileError& e) {
    return e.what();
  }
  return "no error";
}

const char* kMinimal = R"(<world name="w">
  <camera x="0.4" y="-0.9" z="0.9" look_at="0.45 0 0"/>
</world>)";

TEST(WorldFile, LoadsReferenceWorld) {
  const WorldDescription w = loadWorldFile(LASERBT_REFERENCE_WORLD);
  EXPECT_EQ(w.name, "reference");
  for (const char* name :
       {"bread", "bottle", "wooden_block", "container", "soft_ball", "small_glass"}) {
    const WorldObject* o = w.find(name);
    ASSERT_NE(o, nullptr) << name;
    const Eigen::Vector3d p = o->X_BaseObject.translation();
    EXPECT_GE(p.x(), 0.15) << name;
    EXPECT_LE(p.x(), 0.75) << name;
    EXPECT_GE(p.y(), -0.35) << name;
    EXPECT_LE(p.y(), 0.35) << name;
  }
  EXPECT_EQ(w.find("bottle")->parts.size(), 2u);
  EXPECT_FALSE(w.find("container")->graspable);
  // Keyboard: 2 x 5 buttons of 0.105 x 0.099 centred near (0.45, 0.50).
  ASSERT_TRUE(w.keyboard.present);
  ASSERT_EQ(w.keyboard.buttons.size(), 10u);
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const KeyboardButtonSpec& b : w.keyboard.buttons) {
    EXPECT_DOUBLE_EQ(b.width, 0.105);
    EXPECT_DOUBLE_EQ(b.height, 0.099);
    mean += w.buttonCenter(b.name) / 10.0;
  }
  EXPECT_NEAR(mean.x(), 0.45, 0.01);
  EXPECT_NEAR(mean.y(), 0.50, 0.01);
  EXPECT_EQ(w.keyboard.buttons[0].label, "+x");
  EXPECT_NE(w.keyboard.layout_path.find("paper_keyboard.xml"), std::string::npos);
  // Camera on the pole, optical axis toward the workspace.
  EXPECT_TRUE(w.camera.X_BaseCamera.translation().isApprox(Eigen::Vector3d(0.4, -0.9, 0.9)));
  const Eigen::Vector3d axis = w.camera.X_BaseCamera.linear().col(2);
  const Eigen::Vector3d to_target =
      (Eigen::Vector3d(0.45, 0, 0) - Eigen::Vector3d(0.4, -0.9, 0.9)).normalized();
  EXPECT_NEAR(axis.dot(to_target), 1.0, 1e-9);
  EXPECT_EQ(w.camera.intrinsics.width, 640);
  EXPECT_DOUBLE_EQ(w.camera.frame_rate_hz, 30.0);
  EXPECT_TRUE(w.user.head.isApprox(Eigen::Vector3d(1.05, 0.0, 0.45)));
  EXPECT_TRUE(w.robot.initial_joints.empty());
  EXPECT_NE(w.robot.urdf.find("motion/models/assistive_arm.urdf"), std::string::npos);
  EXPECT_EQ(w.robot.urdf.find(".."), std::string::npos);  // resolved and normalised
  EXPECT_NEAR(w.table.topZ(), 0.0, 1e-12);
  EXPECT_TRUE(w.table.covers({0.79, 0.59, 0.0}));
  EXPECT_FALSE(w.table.covers({0.81, 0.0, 0.0}));
}

TEST(WorldFile, MinimalWorldHasDefaults) {
  const WorldDescription w = parseWorld(kMinimal, "min.xml");
  EXPECT_EQ(w.name, "w");
  EXPECT_TRUE(w.objects.empty());
  EXPECT_FALSE(w.keyboard.present);
  EXPECT_DOUBLE_EQ(w.table.size.x(), 0.8);
  EXPECT_DOUBLE_EQ(w.camera.intrinsics.cx, 320.0);
}

TEST(WorldFile, RobotPoseConvertsWorldToBaseLink) {
  const WorldDescription w = parseWorld(R"(<world>
  <robot x="1" y="0" z="0" yaw="1.5707963267948966" initial_joints="0.1 -0.2 0.3"/>
  <camera x="1" y="1" z="1" look_at="0 1 0.5" />
  <object name="o" x="1" y="1" z="0"><sphere radius="0.02"/></object>
</world>)",
                                        "t.xml");
  EXPECT_TRUE(w.objects[0].X_BaseObject.translation().isApprox(Eigen::Vector3d(1, 0, 0), 1e-9));
  EXPECT_EQ(w.robot.initial_joints, (std::vector<double>{0.1, -0.2, 0.3}));
}

TEST(WorldFile, InlineKeyboardAndParts) {
  const WorldDescription w = parseWorld(R"(<world>
  <camera x="0.4" y="-0.9" z="0.9" look_at="0.45 0 0"/>
  <keyboard name="small" sheet_width="0.3" sheet_height="0.2">
    <pose x="0.4" y="0.5" yaw="0"/>
    <button name="go" label="GO" x="-0.06" y="0"/>
    <button name="stop" x="0.06" y="0" width="0.1" height="0.08"/>
  </keyboard>
  <object name="cup"><cylinder z="0.05" radius="0.03" length="0.1" material="glossy" color="1 0 0"/>
    <capsule radius="0.01" length="0.05"/><box size="0.1 0.2 0.3" x="0.2"/></object>
</world>)",
                                        "t.xml");
  ASSERT_EQ(w.keyboard.buttons.size(), 2u);
  EXPECT_EQ(w.keyboard.buttons[0].label, "GO");
  EXPECT_EQ(w.keyboard.buttons[1].label, "stop");
  EXPECT_TRUE(w.buttonCenter("stop").isApprox(Eigen::Vector3d(0.46, 0.5, 0.0)));
  ASSERT_EQ(w.objects[0].parts.size(), 3u);
  EXPECT_EQ(w.objects[0].parts[0].shape, PartShape::kCylinder);
  EXPECT_DOUBLE_EQ(w.objects[0].parts[0].material.color.x(), 1.0);
  EXPECT_EQ(w.objects[0].parts[1].shape, PartShape::kCapsule);
  EXPECT_TRUE(w.objects[0].parts[2].dims.isApprox(Eigen::Vector3d(0.1, 0.2, 0.3)));
  EXPECT_THROW(w.buttonCenter("nope"), std::out_of_range);
}

TEST(WorldFile, SpotAndTremorSettings) {
  const WorldDescription w = parseWorld(R"(<world>
  <camera x="0.4" y="-0.9" z="0.9" look_at="0.45 0 0"/>
  <user tremor="0.005"/>
  <spot noise="0.001" dropout="0.1"/>
</world>)",
                                        "t.xml");
  EXPECT_DOUBLE_EQ(w.user.tremor_amplitude, 0.005);
  EXPECT_DOUBLE_EQ(w.spot.noise, 0.001);
  EXPECT_DOUBLE_EQ(w.spot.dropout, 0.1);
  EXPECT_EQ(
      errorOf("<world>\n<camera look_at=\"0 0 0\" x=\"1\"/>\n<spot dropout=\"2\"/>\n</world>"),
      "test.xml:3: error: <spot> needs noise >= 0 and dropout in 0..1, got noise 0.002, "
      "dropout 2");
}

TEST(WorldFile, SyntaxErrorNamesLine) {
  // tinyxml2 names the line of the element it could not finish.
  EXPECT_EQ(errorOf("<world>\n<camera x=\"1\"\n</world>").rfind("test.xml:2: error: ", 0), 0u)
      << errorOf("<world>\n<camera x=\"1\"\n</world>");
}

TEST(WorldFile, UnknownElementNamesLineAndTag) {
  const std::string e =
      errorOf("<world>\n  <camera look_at=\"0 0 0\" x=\"1\"/>\n  <lamp/>\n</world>");
  EXPECT_EQ(e,
            "test.xml:3: error: unknown element <lamp> in <world> (known: robot, table, "
            "camera, user, keyboard, spot, lighting, object)");
}

TEST(WorldFile, BadNumberNamesAttributeAndValue) {
  const std::string e =
      errorOf("<world>\n<camera look_at=\"0 0 0\" x=\"1\"/>\n<table x_min=\"zero\"/>\n</world>");
  EXPECT_EQ(e, "test.xml:3: error: attribute 'x_min' of <table> is not a finite number: 'zero'");
}

TEST(WorldFile, UnknownAttributeIsAnError) {
  const std::string e = errorOf(
      "<world>\n<camera look_at=\"0 0 0\" x=\"1\"/>\n<object name=\"a\">\n<sphere radius=\"0.1\" "
      "colour=\"1 0 0\"/></object>\n</world>");
  EXPECT_EQ(e, "test.xml:4: error: unknown attribute 'colour' on <sphere>");
}

TEST(WorldFile, ObjectErrors) {
  const std::string head = "<world>\n<camera look_at=\"0 0 0\" x=\"1\"/>\n";
  EXPECT_EQ(errorOf(head + "<object name=\"a\"><sphere radius=\"0.1\"/></object>\n"
                           "<object name=\"a\"><sphere radius=\"0.1\"/></object></world>"),
            "test.xml:4: error: duplicate object name 'a'");
  EXPECT_EQ(errorOf(head + "<object name=\"a\"/></world>"),
            "test.xml:3: error: <object> 'a' has no shapes");
  EXPECT_EQ(errorOf(head + "<object name=\"a\">\n<sphere radius=\"-1\"/></object></world>"),
            "test.xml:4: error: attribute 'radius' of <sphere> must be > 0, got -1");
  EXPECT_EQ(errorOf(head + "<object name=\"a\">\n<cone radius=\"1\"/></object></world>"),
            "test.xml:4: error: unknown element <cone> in <object> (known: box, sphere, cylinder, "
            "capsule)");
  EXPECT_EQ(errorOf(head + "<object name=\"a\">\n<box/></object></world>"),
            "test.xml:4: error: <box> needs attribute 'size'");
  EXPECT_EQ(errorOf(head + "<object name=\"a\">\n<box size=\"1 2\"/></object></world>"),
            "test.xml:4: error: attribute 'size' of <box> needs 3 numbers, got '1 2'");
  EXPECT_EQ(errorOf(head + "<object name=\"a\">\n<box size=\"1 1 1\" material=\"gold\"/>"
                           "</object></world>"),
            "test.xml:4: error: unknown material 'gold' (known: plain, glossy, wood, cloth, "
            "tiles, checker, white, black)");
}

TEST(WorldFile, WorldLevelErrors) {
  EXPECT_EQ(errorOf("<scene/>"), "test.xml:1: error: the root element must be <world>");
  EXPECT_EQ(errorOf("<world>\n</world>"), "test.xml:1: error: <world> needs a <camera>");
  EXPECT_EQ(errorOf("<world>\n<camera look_at=\"0 0 0\" x=\"1\"/>\n<camera/>\n</world>"),
            "test.xml:3: error: more than one <camera> in <world>");
  EXPECT_EQ(errorOf("<world>\n<camera look_at=\"0 0 0\" x=\"1\"/>\n<table x_min=\"1\" "
                    "x_max=\"0\"/>\n</world>"),
            "test.xml:3: error: <table> needs x_min < x_max and y_min < y_max, got x 1..0, y "
            "-0.6..0.6");
  EXPECT_NE(errorOf("<world>\n<camera look_at=\"0 0 0\"/>\n</world>")
                .find("test.xml:2: error: "
                      "bad camera aim"),
            std::string::npos);
}

TEST(WorldFile, KeyboardErrors) {
  const std::string head = "<world>\n<camera look_at=\"0 0 0\" x=\"1\"/>\n";
  EXPECT_EQ(errorOf(head + "<keyboard>\n<button name=\"a\" x=\"0.3\"/>\n</keyboard></world>"),
            "test.xml:3: error: button 'a' leaves the 0.25 x 0.53 m sheet");
  EXPECT_EQ(errorOf(head + "<keyboard>\n<button name=\"a\"/>\n<button name=\"a\" y=\"0.1\"/>"
                           "</keyboard></world>"),
            "test.xml:5: error: duplicate button name 'a'");
  EXPECT_EQ(errorOf(head + "<keyboard/></world>"), "test.xml:3: error: <keyboard> has no buttons");
  const std::string missing = errorOf(head + "<keyboard layout=\"nothing.xml\"/></world>", "/tmp");
  EXPECT_EQ(missing, "test.xml:3: error: cannot read keyboard layout '/tmp/nothing.xml'");
}

TEST(WorldFile, ErrorInsideLayoutNamesLayoutFileAndLine) {
  const std::string dir = LASERBT_SIM_WORLD_TEST_DATA;
  const std::string e = errorOf(
      "<world>\n<camera look_at=\"0 0 0\" x=\"1\"/>\n<keyboard layout=\"bad_layout.xml\"/></world>",
      dir);
  EXPECT_EQ(e, dir + "/bad_layout.xml:4: error: attribute 'width' of <button> must be > 0, got 0");
}

TEST(WorldFile, MissingFileIsAnError) {
  try {
    loadWorldFile("/nonexistent/world.xml");
    FAIL() << "no error";
  } catch (const WorldFileError& e) {
    EXPECT_STREQ(e.what(), "/nonexistent/world.xml:0: error: cannot read world file");
    EXPECT_EQ(e.line(), 0);
  }
}

}  // namespace
}  // namespace laserbt::drivers::sim::world
