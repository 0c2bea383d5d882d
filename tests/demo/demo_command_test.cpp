// `laserbt demo --out DIR`, run as a user runs it (the real binary, through a shell).

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <nlohmann/json.hpp>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

namespace {

namespace fs = std::filesystem;

struct CommandRun {
  int exit_code = -1;
  std::string output;
};

CommandRun laserbt(const std::string& args) {
  CommandRun run;
  FILE* pipe = popen((std::string("'") + LASERBT_BINARY + "' " + args + " 2>&1").c_str(), "r");
  if (!pipe) return run;
  std::array<char, 512> buf{};
  while (std::fgets(buf.data(), static_cast<int>(buf.size()), pipe)) run.output += buf.data();
  const int status = pclose(pipe);
  run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return run;
}

std::size_t lineCount(const fs::path& file) {
  std::ifstream in(file);
  std::size_t n = 0;
  for (std::string line; std::getline(in, line);) n += !line.empty();
  return n;
}

TEST(DemoCommand, RunsBothTasksAndWritesLogsPlotsStripAndSummary) {
  const fs::path out = fs::temp_directory_path() / "laserbt_demo_command_test";
  fs::remove_all(out);
  const CommandRun run = laserbt("demo --out '" + out.string() + "'");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("PASS bread"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("PASS bottle"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("demo: OK"), std::string::npos) << run.output;
  for (const char* task : {"bread", "bottle"}) {
    const fs::path log = out / (std::string(task) + "_run.jsonl");
    ASSERT_TRUE(fs::exists(log)) << log;
    EXPECT_GT(lineCount(log), 50u) << log;  // a line every 0.1 s of a run of many seconds
    EXPECT_GT(fs::file_size(out / (std::string(task) + "_plot.png")), 10000u) << task;
    EXPECT_TRUE(fs::exists(out / (std::string(task) + "_plot.svg"))) << task;
  }
  EXPECT_GT(fs::file_size(out / "camera_strip.png"), 10000u);

  std::ifstream summary_file(out / "summary.json");
  const nlohmann::json summary = nlohmann::json::parse(summary_file);
  EXPECT_TRUE(summary["ok"].get<bool>());
  ASSERT_EQ(summary["tasks"].size(), 2u);
  EXPECT_EQ(summary["tasks"][0]["name"], "bread");
  EXPECT_TRUE(summary["tasks"][0]["passed"].get<bool>());
  EXPECT_EQ(summary["tasks"][1]["name"], "bottle");
  EXPECT_TRUE(summary["tasks"][1]["passed"].get<bool>());
  EXPECT_EQ(summary["strip"], "camera_strip.png");
  // The reaching comparison is printed next to the paper's figures.
  EXPECT_NE(run.output.find("paper: time to complete 26.9 +- 7.1 s, final error 30 +- 5 mm"),
            std::string::npos)
      << run.output;
}

TEST(DemoCommand, UnwritableOutputFolderIsAnError) {
  const fs::path file = fs::temp_directory_path() / "laserbt_demo_command_test_file";
  { std::ofstream(file) << "x"; }
  const CommandRun run = laserbt("demo --no-reaching --out '" + (file / "sub").string() + "'");
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_NE(run.output.find("laserbt: error: demo: cannot create the output folder '" +
                            (file / "sub").string() + "'"),
            std::string::npos)
      << run.output;
}

TEST(DemoCommand, TaskOptionNeedsNameAndScenario) {
  const CommandRun run = laserbt("demo --no-reaching --task look_around.xml");
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_NE(run.output.find("laserbt: error: demo: --task takes NAME=SCENARIO, got "
                            "'look_around.xml'"),
            std::string::npos)
      << run.output;
}

}  // namespace
