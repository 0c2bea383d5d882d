// tools/plot_run.py, run as the demo runs it: /usr/bin/python3 on a run log.

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <opencv2/imgcodecs.hpp>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>

namespace {

namespace fs = std::filesystem;

struct ToolRun {
  int exit_code = -1;
  std::string output;  // stdout and stderr
};

ToolRun plotRun(const std::string& args) {
  const std::string command =
      std::string("/usr/bin/python3 '") + LASERBT_PLOT_TOOL + "' " + args + " 2>&1";
  ToolRun run;
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) return run;
  std::array<char, 512> buf{};
  while (std::fgets(buf.data(), static_cast<int>(buf.size()), pipe)) run.output += buf.data();
  const int status = pclose(pipe);
  run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return run;
}

fs::path scratchDir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("laserbt_plot_run_test_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

/// One run-log line in the daemon's format at time t [s].
std::string record(double t, std::mt19937& rng, const std::string& active, bool spot) {
  std::normal_distribution<double> noise(0.0, 0.002);
  char buf[1024];
  std::snprintf(buf, sizeof buf,
                R"({"t_s": %.1f, "frame": {"sequence": %d, "stamp_ns": %lld}, )"
                R"("spot": %s, "joints": {"position": [0,0,0,0,0,0], "velocity": [0,0,0,0,0,0]}, )"
                R"("tool": {"position": [%.4f, 0.0, 0.3], "rpy": [3.14159, 0.0, %.4f], )"
                R"("linear_velocity": [0.025, 0.0, 0.0], "angular_velocity": [0.0, 0.0, 0.25]}, )"
                R"("target": [0.5, 0.1, 0.05], )"
                R"("gripper": {"position": 0.06, "effort": 0.0, "holding": false}, )"
                R"("mode": "running", "active": %s, "command": {"kind": "twist"}})",
                t, static_cast<int>(t * 30), static_cast<long long>(t * 1e9),
                spot ? (std::string(R"({"pixel": [320, 240], "point": [)") +
                        std::to_string(0.5 + noise(rng)) + ", 0.1, 0.0], \"confidence\": 0.9}")
                           .c_str()
                     : "null",
                0.3 + 0.025 * t, 3.0 - 0.25 * t,  // yaw crosses -pi: the tool unwraps it
                active.empty() ? "null" : ("\"" + active + "\"").c_str());
  return buf;
}

void writeLines(const fs::path& file, const std::vector<std::string>& lines) {
  std::ofstream out(file);
  for (const std::string& l : lines) out << l << '\n';
}

TEST(PlotRun, DrawsASyntheticRunLogToPngAndSvg) {
  std::mt19937 rng(42);
  std::vector<std::string> lines;
  for (int i = 0; i < 60; ++i) {
    const double t = 0.1 * i;
    lines.push_back(record(t, rng, t < 2 ? "" : (t < 4 ? "PlanAndGo" : "TwistJog"), i % 10 != 0));
  }
  const fs::path dir = scratchDir("ok");
  writeLines(dir / "run.jsonl", lines);
  const ToolRun run = plotRun("--svg '" + (dir / "run.jsonl").string() + "'");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("60 records, 5.9 s, 2 command segments"), std::string::npos)
      << run.output;
  const cv::Mat png = cv::imread((dir / "run.png").string());
  ASSERT_FALSE(png.empty());
  EXPECT_EQ(png.cols, 1000);
  EXPECT_EQ(png.rows, 1300);
  ASSERT_TRUE(fs::exists(dir / "run.svg"));
  std::ifstream svg(dir / "run.svg");
  std::string head(200, '\0');
  svg.read(head.data(), 200);
  EXPECT_NE(head.find("<svg"), std::string::npos);
}

TEST(PlotRun, SeveralRunLogsInOneCallWithNamedOutputs) {
  std::mt19937 rng(7);
  const fs::path dir = scratchDir("several=paths");  // an "=" in the path too
  writeLines(dir / "a.jsonl", {record(0.0, rng, "", true), record(0.1, rng, "Grip", true)});
  writeLines(dir / "b.jsonl", {record(0.0, rng, "Stop", false)});
  const ToolRun run =
      plotRun("'" + (dir / "a.jsonl").string() + "=" + (dir / "first.png").string() + "' '" +
              (dir / "b.jsonl").string() + "'");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_TRUE(fs::exists(dir / "first.png"));
  EXPECT_TRUE(fs::exists(dir / "b.png"));
  EXPECT_FALSE(fs::exists(dir / "a.png"));
}

TEST(PlotRun, MalformedLinesAreReportedWithTheirLineNumber) {
  std::mt19937 rng(3);
  const fs::path dir = scratchDir("bad");
  const std::string good = record(0.0, rng, "", true);
  struct Case {
    std::string bad_line;
    std::string message;
  } cases[] = {
      {R"({"t_s": 0.2, "tool": )", "not valid JSON"},
      {R"([1, 2])", "a line must hold one JSON object"},
      {R"({"tool": {}})", "missing 't_s'"},
      {R"({"t_s": 0.2, "spot": null})", "missing 'tool'"},
      {R"({"t_s": 0.2, "tool": {"position": [1, 2]}})",
       "'tool.position' must be a list of 3 numbers, got [1, 2]"},
      {R"({"t_s": "soon", "tool": {}})", "'t_s' must be a finite number, got \"soon\""},
      {R"({"t_s": -1.0, "tool": {}})",
       "'t_s' goes back from 0.1 to -1 (does the file hold more than one run?)"},
  };
  for (const Case& c : cases) {
    writeLines(dir / "bad.jsonl", {good, record(0.1, rng, "", true), "", c.bad_line});
    const ToolRun run = plotRun("'" + (dir / "bad.jsonl").string() + "'");
    EXPECT_EQ(run.exit_code, 1) << c.bad_line;
    EXPECT_NE(run.output.find((dir / "bad.jsonl").string() + ":4: error: " + c.message),
              std::string::npos)
        << run.output;
    EXPECT_FALSE(fs::exists(dir / "bad.png"));
  }
}

TEST(PlotRun, MissingAndEmptyFilesAreErrors) {
  const fs::path dir = scratchDir("missing");
  ToolRun run = plotRun("'" + (dir / "nope.jsonl").string() + "'");
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_NE(run.output.find((dir / "nope.jsonl").string() + ": error: no such file"),
            std::string::npos)
      << run.output;
  writeLines(dir / "empty.jsonl", {"", "  "});
  run = plotRun("'" + (dir / "empty.jsonl").string() + "'");
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_NE(run.output.find("empty.jsonl: error: no records (empty run log)"), std::string::npos)
      << run.output;
  run = plotRun("-o x.png a.jsonl b.jsonl");
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.output.find("-o/--out needs exactly one run log"), std::string::npos) << run.output;
}

TEST(PlotRun, OrientationStaysContinuousAcrossTheTopGraspFlip) {
  // (pi, 0, y) and (0, pi, y + pi) are one rotation, and roll wraps at +-pi: the plotted curves
  // must not jump where the logger switches form.
  const std::string script =
      "import sys, math; sys.path.insert(0, '" +
      fs::path(LASERBT_PLOT_TOOL).parent_path().string() +
      "'); import plot_run; pi = math.pi; "
      "rows = plot_run.continuous_rpy([(pi - 0.01, 0, 1.0), (-pi + 0.01, 0, 1.1), "
      "(0.02, pi - 0.01, 1.2 - pi), (pi, 0, 1.3 - 2 * pi)]); "
      "print(' '.join('%.3f,%.3f,%.3f' % tuple(r) for r in rows))";
  FILE* pipe = popen(("/usr/bin/python3 -c \"" + script + "\" 2>&1").c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  std::string output;
  std::array<char, 512> buf{};
  while (std::fgets(buf.data(), static_cast<int>(buf.size()), pipe)) output += buf.data();
  pclose(pipe);
  EXPECT_EQ(output, "3.132,0.000,1.000 3.152,0.000,1.100 3.162,0.010,1.200 3.142,0.000,1.300\n");
}

}  // namespace
