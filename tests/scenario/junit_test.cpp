#include "apps/scenario/junit.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

namespace laserbt::apps::scenario {
namespace {

ScenarioResult sample() {
  ScenarioResult r;
  r.name = "bread & <butter>";
  r.file = "trees/scenarios/x.xml";
  r.wall_seconds = 0.25;
  StepOutcome ok;
  ok.index = 0;
  ok.line = 3;
  ok.description = "point at bread for 3.5 s";
  ok.end = fromSeconds(4.0);
  StepOutcome bad;
  bad.index = 1;
  bad.line = 4;
  bad.passed = false;
  bad.description = "expect gripper holding";
  bad.message = "opening 0.080 m, \"not\" holding";
  bad.start = fromSeconds(4.0);
  bad.end = fromSeconds(9.5);
  r.steps = {ok, bad};
  r.measurements.push_back({"target_1.time", 12.5, "s", 5});
  return r;
}

TEST(JUnit, WritesSuitesCasesAndEscapedFailures) {
  const std::string xml = toJUnitXml({sample()});
  EXPECT_NE(xml.find("<testsuites name=\"laserbt test-tree\" tests=\"2\" failures=\"1\" "
                     "errors=\"0\" time=\"0.250\">"),
            std::string::npos)
      << xml;
  EXPECT_NE(xml.find("<testsuite name=\"bread &amp; &lt;butter&gt;\""), std::string::npos);
  EXPECT_NE(xml.find("name=\"1: point at bread for 3.5 s\" file=\"trees/scenarios/x.xml\" "
                     "line=\"3\" time=\"4.000\"/>"),
            std::string::npos)
      << xml;
  EXPECT_NE(xml.find("<failure message=\"opening 0.080 m, &quot;not&quot; holding\">"
                     "trees/scenarios/x.xml:4: expect gripper holding: opening 0.080 m, "
                     "&quot;not&quot; holding</failure>"),
            std::string::npos)
      << xml;
  EXPECT_NE(xml.find("<property name=\"target_1.time [s]\" value=\"12.5\"/>"), std::string::npos);
}

TEST(JUnit, ReportsInvalidFilesAsErrors) {
  const std::string xml =
      toJUnitXml({}, {{"bad.xml", "bad.xml:2: error: <wait> needs the attribute 'for'"}});
  EXPECT_NE(xml.find("tests=\"1\" failures=\"0\" errors=\"1\""), std::string::npos) << xml;
  EXPECT_NE(xml.find("<error message=\"invalid scenario\">bad.xml:2: error: &lt;wait&gt; needs "
                     "the attribute &apos;for&apos;</error>"),
            std::string::npos)
      << xml;
}

TEST(JUnit, WritesTheFileAndNamesItWhenItCannot) {
  const auto path = std::filesystem::temp_directory_path() / "laserbt_junit_test.xml";
  writeJUnitXml(path, {sample()});
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  EXPECT_EQ(ss.str(), toJUnitXml({sample()}));
  std::filesystem::remove(path);
  try {
    writeJUnitXml("/nonexistent-dir/out.xml", {});
    FAIL() << "expected an exception";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "cannot write the JUnit file '/nonexistent-dir/out.xml'");
  }
}

}  // namespace
}  // namespace laserbt::apps::scenario
