// `laserbt run` as a user runs it: the real binary started with fork/exec on a config with the
// example plugin, probed over HTTP, stopped with SIGTERM (expect exit 0 and a stopped arm).

// Before the POSIX headers: one of them defines a macro that breaks Eigen's headers.
#include "daemon_test_support.h"

#include <gtest/gtest.h>
#include <httplib.h>
#include <nlohmann/json.hpp>

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <regex>
#include <string>
#include <thread>
#include <vector>

namespace laserbt::daemon {
namespace {

/// A child process with its stderr on a pipe.
class Child {
 public:
  explicit Child(std::vector<std::string> args) {
    int fds[2];
    if (pipe(fds) != 0) throw std::runtime_error("pipe failed");
    pid_ = fork();
    if (pid_ == 0) {
      dup2(fds[1], STDERR_FILENO);
      const int devnull = open("/dev/null", O_WRONLY);
      dup2(devnull, STDOUT_FILENO);
      close(fds[0]);
      close(fds[1]);
      std::vector<char*> argv;
      for (auto& a : args) argv.push_back(a.data());
      argv.push_back(nullptr);
      execv(argv[0], argv.data());
      _exit(127);
    }
    close(fds[1]);
    err_ = fds[0];
  }
  ~Child() {
    if (pid_ > 0 && !reaped_) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
    close(err_);
  }

  /// Reads stderr until `re` matches a line or `timeout` passes; returns the match group 1.
  std::string waitFor(const std::regex& re, std::chrono::milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < deadline) {
      std::smatch m;
      if (std::regex_search(text_, m, re)) return m.size() > 1 ? m[1].str() : m[0].str();
      pollfd p{err_, POLLIN, 0};
      if (poll(&p, 1, 50) > 0) {
        char buf[4096];
        const ssize_t n = read(err_, buf, sizeof buf);
        if (n <= 0) break;
        text_.append(buf, static_cast<std::size_t>(n));
      }
    }
    std::smatch m;
    if (std::regex_search(text_, m, re)) return m.size() > 1 ? m[1].str() : m[0].str();
    return {};
  }

  /// Waits (bounded) for the exit; returns the exit status, or -1 on timeout / signal death.
  int waitExit(std::chrono::milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < deadline) {
      int status = 0;
      if (waitpid(pid_, &status, WNOHANG) == pid_) {
        reaped_ = true;
        drain();
        return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return -1;
  }
  void signal(int sig) { kill(pid_, sig); }
  const std::string& stderrText() const { return text_; }

 private:
  void drain() {
    char buf[4096];
    ssize_t n;
    while ((n = read(err_, buf, sizeof buf)) > 0) text_.append(buf, static_cast<std::size_t>(n));
  }
  pid_t pid_ = -1;
  int err_ = -1;
  bool reaped_ = false;
  std::string text_;
};

/// Starts `laserbt run` on the example plugin, starts the tree over HTTP, sends `sig`.
void expectCleanExitOn(int sig, const std::string& name) {
  const auto dir = test::testDir();
  const auto tree = dir / "tree.xml";
  test::writeFile(tree, test::treeXml("Sleeper", "    <Sleep msec=\"100000\"/>"));
  const auto config = dir / "daemon.xml";
  test::writeFile(config, test::configXml(tree));
  Child child({LASERBT_BINARY, "run", "--config", config.string(), "--listen", "127.0.0.1:0"});
  const std::string port = child.waitFor(
      std::regex("control API listening on 127\\.0\\.0\\.1:([0-9]+)"), std::chrono::seconds(10));
  ASSERT_FALSE(port.empty()) << child.stderrText();

  httplib::Client client("127.0.0.1", std::stoi(port));
  client.set_connection_timeout(1, 0);
  client.set_read_timeout(2, 0);
  auto res = client.Post("/start", "", "text/plain");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 200);
  res = client.Get("/status");
  ASSERT_TRUE(res);
  EXPECT_EQ(nlohmann::json::parse(res->body)["mode"], "running");

  child.signal(sig);
  EXPECT_EQ(child.waitExit(std::chrono::seconds(5)), 0) << child.stderrText();
  EXPECT_NE(child.stderrText().find("received " + name + "; shutting down"), std::string::npos)
      << child.stderrText();
  EXPECT_NE(child.stderrText().find("daemon stopped; arm stopped"), std::string::npos)
      << child.stderrText();
}

TEST(RunCommandTest, SigtermStopsArmAndExitsZero) { expectCleanExitOn(SIGTERM, "SIGTERM"); }

TEST(RunCommandTest, SigintStopsArmAndExitsZero) { expectCleanExitOn(SIGINT, "SIGINT"); }

TEST(RunCommandTest, WithoutConfigRunsTheSimulatedWorldWithTheShippedTree) {
  Child child({LASERBT_BINARY, "run", "--listen", "127.0.0.1:0"});
  const std::string port = child.waitFor(
      std::regex("control API listening on 127\\.0\\.0\\.1:([0-9]+)"), std::chrono::seconds(20));
  ASSERT_FALSE(port.empty()) << child.stderrText();
  httplib::Client client("127.0.0.1", std::stoi(port));
  client.set_connection_timeout(1, 0);
  client.set_read_timeout(2, 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  auto res = client.Get("/status");
  ASSERT_TRUE(res);
  const nlohmann::json status = nlohmann::json::parse(res->body);
  EXPECT_EQ(status["mode"], "running") << res->body;
  EXPECT_EQ(status["tree"]["id"], "LaserInterface") << res->body;
  EXPECT_GT(status["camera"]["frames"].get<int>(), 5) << res->body;  // 30 Hz simulated camera
  child.signal(SIGTERM);
  EXPECT_EQ(child.waitExit(std::chrono::seconds(5)), 0) << child.stderrText();
  EXPECT_NE(child.stderrText().find("daemon stopped; arm stopped"), std::string::npos)
      << child.stderrText();
  // Fast mode's frames carry no picture: its exposure is not said (it would read as black).
  EXPECT_NE(child.stderrText().find("camera: 640x480 frames"), std::string::npos)
      << child.stderrText();
  EXPECT_EQ(child.stderrText().find("camera exposure"), std::string::npos) << child.stderrText();
}

TEST(RunCommandTest, SimConfigWithAnUnknownParameterNamesIt) {
  const auto dir = test::testDir();
  const auto config = dir / "sim.xml";
  test::writeFile(config, "<laserbt_daemon version=\"1\">\n  <devices>\n"
                          "    <camera source=\"sim\">\n      <param key=\"colour\" value=\"red\"/>\n"
                          "    </camera>\n    <arm source=\"sim\"/>\n  </devices>\n"
                          "  <tree file=\"" LASERBT_TREES_DIR "/laser_interface.xml\"/>\n"
                          "</laserbt_daemon>\n");
  Child child({LASERBT_BINARY, "run", "--config", config.string(), "--listen", "127.0.0.1:0"});
  EXPECT_EQ(child.waitExit(std::chrono::seconds(10)), 2);
  EXPECT_NE(child.stderrText().find(config.string() + ":3: error: unknown sim parameter 'colour'"),
            std::string::npos)
      << child.stderrText();
}

// Fast mode runs no detector: a <perception> given for it is said to be ignored, not ignored
// silently. <record> stops the start when its folder holds a recording already.
TEST(RunCommandTest, SimConfigSaysWhatItCannotUse) {
  const auto dir = test::testDir();
  const auto config = dir / "sim.xml";
  const auto recording = dir / "recording";
  const std::string body =
      "<laserbt_daemon version=\"1\">\n  <devices>\n"
      "    <camera source=\"sim\"><param key=\"spot_mode\" value=\"fast\"/></camera>\n"
      "    <arm source=\"sim\"/>\n  </devices>\n"
      "  <tree file=\"" LASERBT_TREES_DIR "/laser_interface.xml\"/>\n"
      "  <perception detector=\"classical\"/>\n";
  test::writeFile(config, body + "</laserbt_daemon>\n");
  {
    Child child({LASERBT_BINARY, "run", "--config", config.string(), "--listen", "127.0.0.1:0"});
    const std::string port = child.waitFor(
        std::regex("control API listening on 127\\.0\\.0\\.1:([0-9]+)"), std::chrono::seconds(20));
    ASSERT_FALSE(port.empty()) << child.stderrText();
    child.signal(SIGTERM);
    EXPECT_EQ(child.waitExit(std::chrono::seconds(5)), 0) << child.stderrText();
    EXPECT_NE(child.stderrText().find(config.string() +
                                      ":7: warning: <perception> does not apply with spot_mode "
                                      "fast"),
              std::string::npos)
        << child.stderrText();
  }
  std::filesystem::create_directories(recording);
  std::ofstream(recording / "recording.json") << R"({"format": "laserbt-recording", "version": 1})";
  test::writeFile(config, body + "  <record dir=\"" + recording.string() +
                              "\"/>\n</laserbt_daemon>\n");
  Child child({LASERBT_BINARY, "run", "--config", config.string(), "--listen", "127.0.0.1:0"});
  EXPECT_EQ(child.waitExit(std::chrono::seconds(20)), 2);
  EXPECT_NE(child.stderrText().find(config.string() + ":8: error: cannot record the camera frames"),
            std::string::npos)
      << child.stderrText();
}

TEST(RunCommandTest, NonLoopbackListenWithoutTokenIsRefused) {
  const auto dir = test::testDir();
  const auto tree = dir / "tree.xml";
  test::writeFile(tree, test::treeXml("Sleeper", "    <Sleep msec=\"100000\"/>"));
  const auto config = dir / "daemon.xml";
  test::writeFile(config, test::configXml(tree));
  Child child({LASERBT_BINARY, "run", "--config", config.string(), "--listen", "0.0.0.0:0"});
  EXPECT_EQ(child.waitExit(std::chrono::seconds(5)), 2);
  EXPECT_NE(child.stderrText().find("non-loopback address '0.0.0.0' without a token"),
            std::string::npos)
      << child.stderrText();
}

}  // namespace
}  // namespace laserbt::daemon
