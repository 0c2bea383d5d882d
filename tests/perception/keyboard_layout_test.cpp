#include "perception/keyboard_layout.h"

#include <gtest/gtest.h>

#include <set>

namespace laserbt::perception {
namespace {

const std::string kShipped = std::string(LASERBT_TREES_DIR) + "/keyboards/paper_keyboard.xml";

TEST(KeyboardLayout, ShippedDefaultHasThePapersTenButtons) {
  const KeyboardLayout k = loadKeyboardLayout(kShipped);
  ASSERT_EQ(k.buttons.size(), 10u);
  const std::set<std::string> expected = {"x_plus",       "x_minus",      "y_plus",   "y_minus",
                                          "z_plus",       "z_minus",      "yaw_plus", "yaw_minus",
                                          "open_gripper", "close_gripper"};
  std::set<std::string> names;
  for (const auto& b : k.buttons) {
    names.insert(b.name);
    EXPECT_DOUBLE_EQ(b.width, 0.105);
    EXPECT_DOUBLE_EQ(b.height, 0.099);
  }
  EXPECT_EQ(names, expected);
  // Centred near (0.45, 0.50) on the table top; the "x" row is furthest from the user (low x).
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& b : k.buttons) mean += k.buttonCenterInBase(b.name);
  mean /= 10.0;
  EXPECT_TRUE(mean.isApprox(Eigen::Vector3d(0.45, 0.50, 0.0), 1e-9)) << mean.transpose();
  EXPECT_LT(k.buttonCenterInBase("x_plus").x(), k.buttonCenterInBase("open_gripper").x());
  EXPECT_LT(k.buttonCenterInBase("x_plus").y(), k.buttonCenterInBase("x_minus").y());
}

TEST(KeyboardLayout, PointOneCentimetreAboveIsOnTheButtonTenIsNot) {
  const KeyboardLayout k = loadKeyboardLayout(kShipped);
  for (const auto& b : k.buttons) {
    const Eigen::Vector3d c = k.buttonCenterInBase(b.name);
    EXPECT_EQ(k.buttonAt(c + Eigen::Vector3d(0, 0, 0.01)), b.name);
    EXPECT_FALSE(k.buttonAt(c + Eigen::Vector3d(0, 0, 0.10))) << b.name;
    EXPECT_EQ(k.buttonAt(c - Eigen::Vector3d(0, 0, 0.01)), b.name);
  }
}

TEST(KeyboardLayout, ButtonEdgesAndOutsideTheSheet) {
  const KeyboardLayout k = loadKeyboardLayout(kShipped);
  const Eigen::Vector3d c = k.buttonCenterInBase("z_plus");
  // Button width 0.105 m runs along base y (sheet x), height 0.099 m along base x.
  EXPECT_EQ(k.buttonAt(c + Eigen::Vector3d(0.0, -0.05, 0.0)), "z_plus");
  EXPECT_EQ(k.buttonAt(c + Eigen::Vector3d(0.0, 0.06, 0.0)), "z_minus");
  EXPECT_EQ(k.buttonAt(c + Eigen::Vector3d(0.048, 0.0, 0.0)), "z_plus");
  EXPECT_EQ(k.buttonAt(c + Eigen::Vector3d(0.052, 0.0, 0.0)), "yaw_plus");
  EXPECT_FALSE(k.buttonAt({0.45, 0.0, 0.0}));  // in the workspace
  EXPECT_FALSE(k.buttonAt({std::nan(""), 0.5, 0.0}));
}

TEST(KeyboardLayout, ErrorsNameFileAndLine) {
  const std::string xml =
      "<keyboard name=\"k\">\n"
      "  <pose x=\"0.4\" y=\"0.5\"/>\n"
      "  <button name=\"a\" x=\"0\" y=\"0\"/>\n"
      "  <button name=\"a\" x=\"0.2\" y=\"0\"/>\n"
      "</keyboard>\n";
  try {
    parseKeyboardLayout(xml, "k.xml");
    FAIL();
  } catch (const LayoutError& e) {
    EXPECT_STREQ(e.what(), "k.xml:4: error: duplicate button name 'a'");
    EXPECT_EQ(e.line(), 4);
  }
  try {
    parseKeyboardLayout("<keyboard>\n<pose x=\"a\" y=\"0\"/>\n</keyboard>", "b.xml");
    FAIL();
  } catch (const LayoutError& e) {
    EXPECT_STREQ(e.what(), "b.xml:2: error: attribute 'x' is not a number: 'a'");
  }
  try {
    parseKeyboardLayout(
        "<keyboard>\n<pose x=\"0\" y=\"0\"/>\n\n<button x=\"0\" y=\"0\"/>\n</keyboard>", "c.xml");
    FAIL();
  } catch (const LayoutError& e) {
    EXPECT_STREQ(e.what(), "c.xml:4: error: <button> needs a non-empty 'name'");
  }
  try {
    parseKeyboardLayout(
        "<keyboard>\n<pose x=\"0\" y=\"0\"/>\n<button name=\"q\" x=\"0\" y=\"0\" "
        "width=\"-1\"/>\n</keyboard>",
        "d.xml");
    FAIL();
  } catch (const LayoutError& e) {
    EXPECT_STREQ(e.what(),
                 "d.xml:3: error: button 'q' needs positive width and height, got -1.000000 x "
                 "0.099000");
  }
  try {
    parseKeyboardLayout("<keyboard>\n  <pose x=\"0\" y=\"0\"/>\n  <knob/>\n</keyboard>", "e.xml");
    FAIL();
  } catch (const LayoutError& e) {
    EXPECT_STREQ(e.what(), "e.xml:3: error: unknown element <knob> in <keyboard>");
  }
  try {
    parseKeyboardLayout("<keyboard>\n<button name=\"q\" x=\"0\" y=\"0\"/>\n</keyboard>", "f.xml");
    FAIL();
  } catch (const LayoutError& e) {
    EXPECT_STREQ(e.what(), "f.xml:1: error: <keyboard> needs a <pose>");
  }
  try {
    parseKeyboardLayout("<keyboard>\n<pose x=\"0\" y=\"0\">\n</keyboard>", "g.xml");
    FAIL();
  } catch (const LayoutError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("g.xml:", 0), 0u) << e.what();
    EXPECT_NE(std::string(e.what()).find("malformed XML"), std::string::npos);
  }
  EXPECT_THROW(loadKeyboardLayout("/nonexistent/k.xml"), LayoutError);
}

TEST(KeyboardLayout, TiltedKeyboardUsesItsOwnPlane) {
  const std::string xml =
      "<keyboard name=\"tilted\" plane_tolerance=\"0.02\">\n"
      "  <pose x=\"0.5\" y=\"0.0\" z=\"0.1\" roll=\"1.5707963267948966\"/>\n"
      "  <button name=\"b\" x=\"0\" y=\"0\" width=\"0.1\" height=\"0.1\"/>\n"
      "</keyboard>\n";
  const KeyboardLayout k = parseKeyboardLayout(xml, "t.xml");
  // Rolled +90 degrees about x: the sheet stands upright, its normal along base -y.
  EXPECT_EQ(k.buttonAt({0.5, -0.015, 0.1}), "b");
  EXPECT_FALSE(k.buttonAt({0.5, -0.025, 0.1}));
  EXPECT_EQ(k.buttonAt({0.54, 0.0, 0.14}), "b");
  EXPECT_THROW(k.buttonCenterInBase("nope"), std::out_of_range);
}

}  // namespace
}  // namespace laserbt::perception
