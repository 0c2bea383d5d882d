// The scenario file parser and validator: what it accepts, and every error text it gives.

#include "apps/scenario/scenario_file.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

namespace laserbt::apps::scenario {
namespace {

namespace fs = std::filesystem;
const fs::path kTrees = LASERBT_TREES_DIR;
const fs::path kScenarios = kTrees / "scenarios";

/// Parses XML as if it were a file in trees/scenarios/ (so ../laser_interface.xml resolves).
Scenario parse(const std::string& xml) { return parseScenario(xml, "test.xml", kScenarios); }

/// The issues of invalid XML, as "LINE: message" strings.
std::vector<std::string> issuesOf(const std::string& xml) {
  try {
    parse(xml);
  } catch (const ScenarioFileError& e) {
    std::vector<std::string> out;
    for (const auto& i : e.issues()) out.push_back(std::to_string(i.line) + ": " + i.message);
    return out;
  }
  return {};
}

std::string wrap(const std::string& steps, const std::string& extra = "") {
  return "<scenario name=\"t\" tree=\"../laser_interface.xml\"" + extra + ">\n" + steps +
         "</scenario>\n";
}

bool contains(const std::vector<std::string>& issues, const std::string& text) {
  for (const auto& i : issues) {
    if (i.find(text) != std::string::npos) return true;
  }
  return false;
}

TEST(ScenarioFile, ParsesEveryStepKind) {
  const Scenario s = parse(wrap(R"(
  <description>all of them</description>
  <mark name="m"/>
  <point object="bread" offset="0 0 0.01" for="3.5"/>
  <point button="close_gripper" for="1.2"/>
  <point point="0.5;0.1;0" />
  <look_away for="2"/>
  <off_table/>
  <wait for="0.5"/>
  <freeze_camera/>
  <unfreeze_camera/>
  <daemon command="reset"/>
  <expect_near object="bread" tolerance="0.03" within="15" axes="xy" settled="true" since="m" measure="b"/>
  <expect_gripper state="holding" object="bread" max_opening="0.05" within="4"/>
  <expect_inside object="wooden_block" container="container"/>
  <expect_still for="3" settle="0.5"/>
  <expect_moved since="m" direction="0 0 2" min="0.01" max="0.1"/>
  <expect_turned since="m" object="bottle" min="1"/>
  <expect_ran node="PlanAndGo"/>
  <expect_never_ran node="go_to_target"/>
  <expect_error kind="planning" contains="reach" within="2"/>
  <expect_no_error kind="camera"/>
  <expect_mode mode="faulted" within="1"/>
)",
                                " seed=\"42\" timeout=\"90\""));
  EXPECT_EQ(s.name, "t");
  EXPECT_EQ(s.description, "all of them");
  EXPECT_EQ(s.seed, 42u);
  EXPECT_DOUBLE_EQ(s.timeout_s, 90.0);
  EXPECT_EQ(s.tree, (kTrees / "laser_interface.xml").lexically_normal());
  EXPECT_TRUE(s.world.empty());
  // No layout given: the reference world's keyboard layout file.
  EXPECT_EQ(fs::path(s.layout).filename(), "paper_keyboard.xml");
  ASSERT_EQ(s.steps.size(), 21u);
  using T = ScenarioStep::Type;
  EXPECT_EQ(s.steps[1].type, T::kPoint);
  EXPECT_EQ(s.steps[1].target.kind, TargetRef::Kind::kObject);
  EXPECT_DOUBLE_EQ(s.steps[1].target.offset.z(), 0.01);
  EXPECT_DOUBLE_EQ(s.steps[1].duration_s, 3.5);
  EXPECT_EQ(s.steps[1].line, 5);
  EXPECT_EQ(s.steps[2].describe(), "point at button close_gripper for 1.2 s");
  EXPECT_DOUBLE_EQ(s.steps[3].target.point.y(), 0.1);
  const ScenarioStep& near = s.steps[10];
  EXPECT_EQ(near.type, T::kExpectNear);
  EXPECT_TRUE(near.planar);
  EXPECT_TRUE(near.settled);
  EXPECT_EQ(near.since, "m");
  EXPECT_EQ(near.name, "b");
  EXPECT_EQ(near.describe(), "expect tool within 0.03 m (xy) of bread at rest within 15 s");
  EXPECT_EQ(s.steps[11].describe(), "expect gripper holding bread at most 0.05 m open within 4 s");
  EXPECT_EQ(s.steps[13].describe(), "expect no motion for 3 s (after 0.5 s to stop)");
  EXPECT_DOUBLE_EQ(s.steps[13].tolerance_m, 0.002);
  EXPECT_DOUBLE_EQ(s.steps[14].direction.z(), 1.0);  // normalised
  EXPECT_EQ(s.steps[15].object, "bottle");
  EXPECT_EQ(s.steps[20].state, "faulted");
  EXPECT_TRUE(s.steps[20].isExpectation());
  EXPECT_FALSE(s.steps[9].isExpectation());
}

TEST(ScenarioFile, ReportsMalformedXmlWithItsLine) {
  const auto issues = issuesOf("<scenario name=\"t\">\n<point\n</scenario>");
  ASSERT_EQ(issues.size(), 1u);
  EXPECT_NE(issues[0].find("malformed XML"), std::string::npos) << issues[0];
}

TEST(ScenarioFile, RejectsAnotherRootElement) {
  const auto issues = issuesOf("<root BTCPP_format=\"4\"/>");
  ASSERT_EQ(issues.size(), 1u);
  EXPECT_EQ(issues[0], "1: the root element must be <scenario>, found <root>");
}

TEST(ScenarioFile, NeedsNameTreeAndSteps) {
  const auto issues = issuesOf("<scenario>\n</scenario>");
  EXPECT_TRUE(contains(issues, "1: <scenario> needs a non-empty attribute 'name'"));
  EXPECT_TRUE(contains(issues, "1: <scenario> needs the attribute 'tree'"));
  EXPECT_TRUE(contains(issues, "1: <scenario> has no steps"));
}

TEST(ScenarioFile, ReportsMissingFiles) {
  const auto issues =
      issuesOf("<scenario name=\"t\" tree=\"nope.xml\">\n<wait for=\"1\"/>\n</scenario>");
  ASSERT_EQ(issues.size(), 1u);
  EXPECT_NE(issues[0].find("1: tree file '"), std::string::npos);
  EXPECT_NE(issues[0].find("nope.xml' does not exist"), std::string::npos);
}

TEST(ScenarioFile, ReportsUnknownElementsAndAttributes) {
  const auto issues = issuesOf(wrap("<point object=\"bread\" fro=\"3\"/>\n<jump/>\n"));
  EXPECT_TRUE(contains(issues,
                       "2: unknown attribute 'fro' on <point>; allowed: object, button, "
                       "point, offset, for"));
  EXPECT_TRUE(contains(issues, "3: unknown element <jump>; expected one of: description, point,"));
}

TEST(ScenarioFile, ReportsBadNumbersAndVectors) {
  const auto issues =
      issuesOf(wrap("<wait for=\"soon\"/>\n<point point=\"1 2\"/>\n<look_away for=\"-1\"/>\n"
                    "<expect_near point=\"0 0 0\" tolerance=\"0\"/>\n",
                    " seed=\"-3\""));
  EXPECT_TRUE(contains(issues, "2: attribute 'for' of <wait> is not a number: 'soon'"));
  EXPECT_TRUE(contains(issues,
                       "3: attribute 'point' of <point> must be three numbers 'x y z', "
                       "got '1 2'"));
  EXPECT_TRUE(contains(issues, "4: attribute 'for' of <look_away> must be >= 0"));
  EXPECT_TRUE(contains(issues, "5: attribute 'tolerance' of <expect_near> must be > 0"));
  EXPECT_TRUE(contains(issues,
                       "1: attribute 'seed' of <scenario> must be a non-negative "
                       "integer, got '-3'"));
}

TEST(ScenarioFile, ChecksObjectsAndButtonsAgainstTheWorld) {
  const auto issues =
      issuesOf(wrap("<point object=\"toast\"/>\n<point button=\"warp_drive\"/>\n"
                    "<expect_inside object=\"soft_ball\" container=\"bucket\"/>\n"));
  EXPECT_TRUE(contains(issues,
                       "2: object 'toast' is not in the world 'reference'; its objects: "
                       "bread, bottle, wooden_block, container, soft_ball, small_glass"));
  EXPECT_TRUE(contains(issues,
                       "3: button 'warp_drive' is not on the keyboard 'paper_keyboard'; "
                       "its buttons: x_plus, x_minus,"));
  EXPECT_TRUE(contains(issues, "4: container 'bucket' is not in the world 'reference'"));
}

TEST(ScenarioFile, ChecksTheCaregiverKeyboardThroughItsWorld) {
  const Scenario s = parse(
      "<scenario name=\"t\" tree=\"../laser_interface_extended.xml\" "
      "world=\"../worlds/caregiver_world.xml\">\n<point button=\"go_home\"/>\n</scenario>");
  EXPECT_EQ(fs::path(s.layout).filename(), "caregiver_keyboard.xml");
  const auto issues = issuesOf(wrap("<point button=\"go_home\"/>\n"));
  EXPECT_TRUE(contains(issues, "2: button 'go_home' is not on the keyboard 'paper_keyboard'"));
}

TEST(ScenarioFile, ReportsWorldErrorsWithTheWorldFilesLine) {
  const fs::path dir = fs::temp_directory_path() / "laserbt_scenario_file_test";
  fs::create_directories(dir);
  std::ofstream(dir / "bad_world.xml") << "<world name=\"w\">\n  <tabel/>\n</world>\n";
  std::ofstream(dir / "s.xml") << "<scenario name=\"t\" tree=\""
                               << (kTrees / "laser_interface.xml").string()
                               << "\" world=\"bad_world.xml\">\n<wait for=\"1\"/>\n</scenario>\n";
  const auto issues = validateScenarioFile(dir / "s.xml");
  ASSERT_FALSE(issues.empty());
  EXPECT_NE(issues[0].file.find("bad_world.xml"), std::string::npos) << issues[0].toString();
  EXPECT_EQ(issues[0].line, 2) << issues[0].toString();
  fs::remove_all(dir);
}

TEST(ScenarioFile, ChecksMarksAndRanges) {
  const auto issues =
      issuesOf(wrap("<expect_moved since=\"later\" direction=\"0 0 1\" min=\"0.2\" max=\"0.1\"/>\n"
                    "<mark name=\"later\"/>\n<expect_turned since=\"later\"/>\n"
                    "<expect_moved since=\"later\" direction=\"0 0 0\" min=\"0\"/>\n"
                    "<expect_still for=\"1\" settle=\"2\"/>\n"));
  EXPECT_TRUE(contains(issues,
                       "2: <expect_moved> uses the mark 'later', which no earlier "
                       "<mark name=\"later\"/> sets"));
  EXPECT_TRUE(contains(issues, "2: <expect_moved> min (0.2) is above max (0.1)"));
  EXPECT_TRUE(contains(issues, "4: <expect_turned> needs 'min', 'max' or both"));
  EXPECT_TRUE(contains(issues, "5: attribute 'direction' of <expect_moved> must not be zero"));
  EXPECT_TRUE(contains(issues, "6: <expect_still> settle (2 s) must be shorter than for (1 s)"));
}

TEST(ScenarioFile, ChecksChoices) {
  const auto issues =
      issuesOf(wrap("<expect_gripper state=\"ajar\"/>\n<daemon/>\n<expect_mode mode=\"asleep\"/>\n"
                    "<point object=\"bread\" button=\"x_plus\"/>\n<expect_gripper state=\"open\" "
                    "object=\"bread\"/>\n"));
  EXPECT_TRUE(contains(issues,
                       "2: attribute 'state' of <expect_gripper> is 'ajar'; expected one "
                       "of: open, closed, holding"));
  EXPECT_TRUE(
      contains(issues, "3: <daemon> needs the attribute 'command' (start, stop, halt, reset)"));
  EXPECT_TRUE(contains(issues, "4: attribute 'mode' of <expect_mode> is 'asleep'"));
  EXPECT_TRUE(contains(issues,
                       "5: <point> needs exactly one of 'object', 'button' or 'point' "
                       "(several given)"));
  EXPECT_TRUE(
      contains(issues, "6: attribute 'object' of <expect_gripper> needs state=\"holding\""));
}

TEST(ScenarioFile, ReportsEveryIssueAsFileLineError) {
  try {
    parse(wrap("<wait/>\n"));
    FAIL() << "expected an error";
  } catch (const ScenarioFileError& e) {
    EXPECT_STREQ(e.what(), "test.xml:2: error: <wait> needs the attribute 'for' (seconds)");
  }
}

TEST(ScenarioFile, LoadsEveryShippedScenario) {
  int count = 0;
  for (const auto& entry : fs::directory_iterator(kScenarios)) {
    if (entry.path().extension() != ".xml") continue;
    ++count;
    const auto issues = validateScenarioFile(entry.path());
    for (const auto& i : issues) ADD_FAILURE() << i.toString();
  }
  EXPECT_GE(count, 10);
}

TEST(ScenarioFile, FindsTheRootElement) {
  EXPECT_EQ(rootElementOf(kTrees / "keyboards/paper_keyboard.xml").name, "keyboard");
  EXPECT_EQ(rootElementOf(kTrees / "laser_interface.xml").name, "root");
  EXPECT_EQ(rootElementOf(kScenarios / "reaching.xml").name, "scenario");
  EXPECT_EQ(rootElementOf(kTrees / "does_not_exist.xml").name, "");
}

}  // namespace
}  // namespace laserbt::apps::scenario
