#include "apps/demo/demo_runner.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

namespace laserbt::apps::demo {
namespace {

namespace fs = std::filesystem;

const fs::path kData = LASERBT_DEMO_TEST_DATA;

/// No python: tests that are not about the plots skip the plot tool's second or two.
const fs::path kNoPython = "/nonexistent/python3";

DemoOptions quickOptions(const std::string& name, std::ostream& progress) {
  DemoOptions o;
  o.out_dir = fs::temp_directory_path() / ("laserbt_demo_runner_test_" + name);
  fs::remove_all(o.out_dir);
  o.tasks = {{"look", kData / "look_around.xml"}};
  o.reaching_scenario.clear();
  o.svg = false;
  o.strip_frames_per_task = 2;
  o.progress = &progress;
  return o;
}

nlohmann::json readJson(const fs::path& file) {
  std::ifstream in(file);
  return nlohmann::json::parse(in);
}

TEST(DemoRunner, PassingTasksLeaveLogsPlotsStripAndSummary) {
  std::ostringstream progress;
  DemoOptions o = quickOptions("pass", progress);
  o.tasks.push_back({"again", kData / "look_around.xml"});
  const DemoResult r = runDemo(o);
  ASSERT_TRUE(r.ok()) << progress.str();
  ASSERT_EQ(r.tasks.size(), 2u);
  for (const TaskOutcome& t : r.tasks) {
    EXPECT_TRUE(t.passed) << t.name;
    EXPECT_TRUE(t.error.empty()) << t.error;
    EXPECT_EQ(t.run_log, o.out_dir / (t.name + "_run.jsonl"));
    EXPECT_TRUE(fs::exists(t.run_log));
    EXPECT_EQ(t.plot, o.out_dir / (t.name + "_plot.png"));
    EXPECT_TRUE(fs::exists(t.plot));
    EXPECT_GT(t.simulated_s, 3.0);  // two rests of 1 s, their turns, look away, still
  }
  EXPECT_TRUE(r.strip_ok) << r.strip_error;
  EXPECT_TRUE(fs::exists(o.out_dir / "camera_strip.png"));
  EXPECT_FALSE(fs::exists(o.out_dir / "look_plot.svg"));
  const std::string text = progress.str();
  EXPECT_NE(text.find("== look: "), std::string::npos) << text;
  EXPECT_NE(text.find("PASS look ("), std::string::npos) << text;
  // Two frames per task from the three rests, those with the spot in view first (bread and
  // bottle, not the look away).
  EXPECT_NE(text.find("camera strip: 4 frames, spot found in "), std::string::npos) << text;
  EXPECT_NE(text.find(" of 4 with a spot in view"), std::string::npos) << text;
  EXPECT_NE(text.find("demo: OK"), std::string::npos) << text;

  const nlohmann::json summary = readJson(o.out_dir / "summary.json");
  EXPECT_TRUE(summary["ok"].get<bool>());
  EXPECT_EQ(summary["tasks"][1]["name"], "again");
  EXPECT_EQ(summary["tasks"][1]["run_log"], "again_run.jsonl");
  EXPECT_FALSE(summary.contains("reaching"));
}

TEST(DemoRunner, RunningTwiceStartsTheRunLogAfresh) {
  std::ostringstream progress;
  DemoOptions o = quickOptions("twice", progress);
  o.python = kNoPython;
  const DemoResult first = runDemo(o);
  ASSERT_TRUE(first.tasks[0].passed) << progress.str();
  const auto size = fs::file_size(first.tasks[0].run_log);
  ASSERT_GT(size, 0u);
  const DemoResult second = runDemo(o);
  ASSERT_TRUE(second.tasks[0].passed) << progress.str();
  // Not appended to (the plot tool would reject a log whose time goes back).
  EXPECT_EQ(fs::file_size(second.tasks[0].run_log), size);
}

TEST(DemoRunner, MissingPythonFailsButWritesEverythingElse) {
  std::ostringstream progress;
  DemoOptions o = quickOptions("nopython", progress);
  o.python = kNoPython;
  const DemoResult r = runDemo(o);
  EXPECT_FALSE(r.ok());
  EXPECT_TRUE(r.tasks[0].passed);
  EXPECT_FALSE(r.plots_ok);
  EXPECT_EQ(r.plot_error,
            "python not found at /nonexistent/python3: plots not written (Debian: apt-get "
            "install python3 python3-matplotlib)");
  EXPECT_NE(progress.str().find("plots: python not found at /nonexistent/python3"),
            std::string::npos);
  EXPECT_TRUE(fs::exists(r.tasks[0].run_log));
  EXPECT_TRUE(r.tasks[0].plot.empty());
  EXPECT_TRUE(fs::exists(o.out_dir / "camera_strip.png"));
  EXPECT_FALSE(readJson(o.out_dir / "summary.json")["ok"].get<bool>());
  EXPECT_NE(progress.str().find("demo: FAILED"), std::string::npos);
}

TEST(DemoRunner, MissingMatplotlibFailsButWritesEverythingElse) {
  std::ostringstream progress;
  DemoOptions o = quickOptions("nomatplotlib", progress);
  // The system python without its site packages: the standard library but no matplotlib.
  o.python = o.out_dir / "python_without_site";
  fs::create_directories(o.out_dir);
  {
    std::ofstream script(o.python);
    script << "#!/bin/sh\nexec /usr/bin/python3 -S \"$@\"\n";
  }
  fs::permissions(o.python, fs::perms::owner_all);
  const DemoResult r = runDemo(o);
  EXPECT_FALSE(r.ok());
  EXPECT_TRUE(r.tasks[0].passed);
  EXPECT_FALSE(r.plots_ok);
  EXPECT_EQ(r.plot_error, "matplotlib is missing for " + o.python.string() +
                              ": plots not written (Debian: apt-get install python3-matplotlib)");
  EXPECT_NE(progress.str().find("plot_run.py: error: matplotlib is not installed"),
            std::string::npos)
      << progress.str();
  EXPECT_TRUE(fs::exists(r.tasks[0].run_log));
  EXPECT_TRUE(fs::exists(o.out_dir / "camera_strip.png"));
  EXPECT_TRUE(fs::exists(o.out_dir / "summary.json"));
}

TEST(DemoRunner, AFailedStepFailsTheDemo) {
  std::ostringstream progress;
  DemoOptions o = quickOptions("fail", progress);
  o.tasks = {{"fails", kData / "fails.xml"}};
  o.python = kNoPython;
  const DemoResult r = runDemo(o);
  EXPECT_FALSE(r.ok());
  ASSERT_EQ(r.tasks.size(), 1u);
  EXPECT_FALSE(r.tasks[0].passed);
  ASSERT_EQ(r.tasks[0].failed_steps.size(), 1u);
  EXPECT_NE(r.tasks[0].failed_steps[0].find("bread"), std::string::npos)
      << r.tasks[0].failed_steps[0];
  EXPECT_TRUE(fs::exists(r.tasks[0].run_log));  // a failed run still leaves its log
  EXPECT_NE(progress.str().find("FAIL fails ("), std::string::npos) << progress.str();
}

TEST(DemoRunner, AnInvalidScenarioIsReportedWithItsLine) {
  std::ostringstream progress;
  DemoOptions o = quickOptions("invalid", progress);
  o.tasks.push_back({"broken", kData / "invalid.xml"});
  o.python = kNoPython;
  const DemoResult r = runDemo(o);
  EXPECT_FALSE(r.ok());
  ASSERT_EQ(r.tasks.size(), 2u);
  EXPECT_TRUE(r.tasks[0].passed);
  EXPECT_FALSE(r.tasks[1].passed);
  EXPECT_NE(r.tasks[1].error.find((kData / "invalid.xml").string() + ":3: error:"),
            std::string::npos)
      << r.tasks[1].error;
  EXPECT_NE(r.tasks[1].error.find("no_such_object"), std::string::npos) << r.tasks[1].error;
  EXPECT_FALSE(fs::exists(r.tasks[1].run_log));
}

TEST(DemoRunner, ReachingFiguresComeFromTheScenarioMeasurements) {
  std::ostringstream progress;
  DemoOptions o = quickOptions("reaching", progress);
  o.reaching_scenario = kData / "measure.xml";
  o.python = kNoPython;
  const DemoResult r = runDemo(o);
  ASSERT_TRUE(r.reaching.has_value());
  EXPECT_TRUE(r.reaching->passed);
  EXPECT_TRUE(r.reaching->error.empty()) << r.reaching->error;
  ASSERT_EQ(r.reaching->targets.size(), 2u);
  EXPECT_EQ(r.reaching->targets[0].name, "near");
  EXPECT_EQ(r.reaching->targets[1].name, "far");
  ASSERT_TRUE(r.reaching->targets[0].time_s && r.reaching->targets[1].time_s);
  // Measured since the start mark: the second comes after the first's rest and the wait.
  EXPECT_GT(*r.reaching->targets[1].time_s, *r.reaching->targets[0].time_s + 0.4);
  ASSERT_TRUE(r.reaching->targets[0].error_m.has_value());
  EXPECT_GT(*r.reaching->targets[0].error_m, 0.0);  // mm in the scenario, m here
  EXPECT_LT(*r.reaching->targets[0].error_m, 2.0);
  // Both measured from the start: the task took as long as the last one.
  ASSERT_TRUE(r.reaching->total_time_s.has_value());
  EXPECT_NEAR(*r.reaching->total_time_s, *r.reaching->targets[1].time_s, 1e-6);
  EXPECT_NE(progress.str().find("paper: time to complete 26.9 +- 7.1 s, final error 30 +- 5 mm"),
            std::string::npos)
      << progress.str();
  const nlohmann::json summary = readJson(o.out_dir / "summary.json");
  EXPECT_EQ(summary["reaching"]["targets"][1]["name"], "far");
  EXPECT_EQ(summary["reaching"]["paper_laser"]["time_s"], 26.9);
}

TEST(DemoRunner, FormatReachingListsTargetsAndThePaper) {
  ReachingFigures f;
  f.passed = true;
  f.targets = {{"t1", 8.25, 0.0123}, {"t2", 17.5, 0.0201}, {"t3", std::nullopt, std::nullopt}};
  f.total_time_s = 25.0;
  const std::string text = formatReaching(f);
  EXPECT_NE(text.find("  t1            8.2       12.3\n"), std::string::npos) << text;
  EXPECT_NE(text.find("  t3            -       -\n"), std::string::npos) << text;
  EXPECT_NE(text.find("ours:  time to complete 25.0 s, final error mean 16.2 mm (worst 20.1 mm)"),
            std::string::npos)
      << text;
  f.error = "trees/scenarios/reaching.xml:4: error: bad";
  EXPECT_NE(formatReaching(f).find("not run: trees/scenarios/reaching.xml:4: error: bad"),
            std::string::npos);
}

TEST(DemoRunner, BadOptionsThrow) {
  DemoOptions o;
  o.tasks.clear();
  EXPECT_THROW(
      {
        try {
          runDemo(o);
        } catch (const std::invalid_argument& e) {
          EXPECT_STREQ(e.what(), "demo: no tasks to run");
          throw;
        }
      },
      std::invalid_argument);
  o.tasks = {{"look", kData / "look_around.xml"}};
  o.strip_frames_per_task = 0;
  try {
    runDemo(o);
    FAIL() << "0 frames accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "demo: strip_frames_per_task must be > 0, got 0");
  }
}

}  // namespace
}  // namespace laserbt::apps::demo
