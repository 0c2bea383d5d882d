// `laserbt test-tree` and `laserbt validate` on scenario files, through the real binary.

#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace {

namespace fs = std::filesystem;
const fs::path kTrees = LASERBT_TREES_DIR;

struct CliRun {
  int code = -1;
  std::string out;  // stdout and stderr
};

CliRun runCli(const std::string& args) {
  const std::string cmd = std::string(LASERBT_BINARY) + " " + args + " 2>&1";
  CliRun r;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf;
  while (fgets(buf.data(), buf.size(), p)) r.out += buf.data();
  const int status = pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

fs::path writeTemp(const std::string& name, const std::string& text) {
  const fs::path dir = fs::temp_directory_path() / "laserbt_test_tree_command";
  fs::create_directories(dir);
  std::ofstream(dir / name) << text;
  return dir / name;
}

std::string scenarioHeader() {
  return "<scenario name=\"probe\" tree=\"" + (kTrees / "laser_interface.xml").string() + "\">\n";
}

TEST(TestTreeCommand, PassingScenarioExitsZeroAndPrintsEveryStep) {
  const fs::path f = writeTemp("pass.xml", scenarioHeader() +
                                               "  <look_away for=\"1\"/>\n"
                                               "  <expect_still for=\"1\"/>\n"
                                               "  <expect_never_ran node=\"PlanAndGo\"/>\n"
                                               "</scenario>\n");
  const fs::path junit = f.parent_path() / "pass_junit.xml";
  const CliRun r = runCli("test-tree " + f.string() + " --junit " + junit.string());
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("  ok   "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("look away for 1 s"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("expect node PlanAndGo never ran  -- no node matching 'PlanAndGo' has run"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("PASS probe: 3 steps"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("1 of 1 scenarios passed"), std::string::npos) << r.out;
  std::ifstream in(junit);
  std::stringstream ss;
  ss << in.rdbuf();
  EXPECT_NE(ss.str().find("tests=\"3\" failures=\"0\""), std::string::npos) << ss.str();
}

TEST(TestTreeCommand, FailingExpectationExitsOneWithJson) {
  const fs::path f = writeTemp("fail.xml", scenarioHeader() +
                                               "  <expect_gripper state=\"holding\"/>\n"
                                               "</scenario>\n");
  const CliRun r = runCli("test-tree " + f.string() + " --json");
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find("  FAIL "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("FAIL probe"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"passed\":false"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"step\":\"expect gripper holding\""), std::string::npos) << r.out;
}

TEST(TestTreeCommand, InvalidScenarioExitsTwoWithFileLine) {
  const fs::path f = writeTemp("invalid.xml", scenarioHeader() +
                                                  "  <point object=\"toast\" for=\"1\"/>\n"
                                                  "</scenario>\n");
  const CliRun r = runCli("test-tree " + f.string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find(f.string() + ":2: error: object 'toast' is not in the world 'reference'"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("INVALID " + f.string()), std::string::npos) << r.out;
}

TEST(TestTreeCommand, UnknownNodeNameIsASetupError) {
  const fs::path f = writeTemp("node.xml", scenarioHeader() +
                                               "  <expect_never_ran node=\"PlanAndGoo\"/>\n"
                                               "</scenario>\n");
  const CliRun r = runCli("test-tree " + f.string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find(f.string() + ":2: error: no node of the tree matches 'PlanAndGoo'"),
            std::string::npos)
      << r.out;
}

TEST(ValidateCommand, DispatchesOnTheRootElement) {
  const fs::path bad_layout = writeTemp(
      "layout.xml",
      "<keyboard name=\"k\">\n  <pose x=\"0\"/>\n  <button x=\"0\" y=\"0\"/>\n</keyboard>\n");
  const fs::path bad_scenario =
      writeTemp("scenario.xml", scenarioHeader() + "  <wait/>\n</scenario>\n");
  const fs::path other = writeTemp("other.xml", "<?xml version=\"1.0\"?>\n<robot/>\n");
  const CliRun ok = runCli("validate " + (kTrees / "keyboards/caregiver_keyboard.xml").string() +
                           " " + (kTrees / "scenarios/reaching.xml").string() + " " +
                           (kTrees / "worlds/caregiver_world.xml").string());
  EXPECT_EQ(ok.code, 0) << ok.out;
  EXPECT_NE(ok.out.find("ok (keyboard 'caregiver_keyboard', 21 buttons)"), std::string::npos)
      << ok.out;
  EXPECT_NE(ok.out.find("ok (scenario 'reaching'"), std::string::npos) << ok.out;
  const CliRun bad = runCli("validate " + bad_layout.string() + " " + bad_scenario.string() + " " +
                            other.string());
  EXPECT_EQ(bad.code, 1) << bad.out;
  EXPECT_NE(bad.out.find(bad_layout.string() + ":2: error: <pose> needs attribute 'y'"),
            std::string::npos)
      << bad.out;
  EXPECT_NE(
      bad.out.find(bad_scenario.string() + ":2: error: <wait> needs the attribute 'for' (seconds)"),
      std::string::npos)
      << bad.out;
  EXPECT_NE(bad.out.find(other.string() + ":2: error: unknown root element <robot>; expected "
                                          "<root> (a tree), <keyboard> (a layout), <scenario> "
                                          "or <world>"),
            std::string::npos)
      << bad.out;
  EXPECT_NE(bad.out.find("3 of 3 files invalid"), std::string::npos) << bad.out;
}

}  // namespace
