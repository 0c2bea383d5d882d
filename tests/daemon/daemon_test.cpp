// The daemon's loops stepped by hand on a ManualClock with the example plugin: commands reach the
// arm, stale commands stop it, every fault ends with a stopped arm, hot reload keeps an invalid
// tree out.

#include "apps/daemon/daemon.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <thread>

#include "apps/daemon/devices.h"
#include "drivers/recording.h"
#include "daemon_test_support.h"

namespace laserbt::daemon {
namespace {

using namespace std::chrono_literals;
using test::configXml;
using test::treeXml;
using test::writeFile;

const std::string kJogTree = treeXml("Jog", "    <JogJoint joint=\"0\" velocity=\"0.5\"/>");
const std::string kSleepTree = treeXml("Sleeper", "    <Sleep msec=\"100000\"/>");

class DaemonTest : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = test::testDir(); }

  /// Builds the daemon on the example plugin; `tree` is written to dir/tree.xml.
  void make(const std::string& tree, const std::string& arm_params = "",
            const std::string& camera_params = "", const std::string& extra = "") {
    tree_file_ = dir_ / "tree.xml";
    writeFile(tree_file_, tree);
    config_ = parseDaemonConfig(configXml(tree_file_, arm_params, camera_params, extra), "test.xml",
                                dir_);
    daemon_ = std::make_unique<Daemon>(config_, DeviceSources().create(config_, clock_), clock_,
                                       test::makeTestRegistry);
  }

  /// Advances the clock in 4 ms steps (the control rate), stepping every loop.
  void run(Duration span) {
    for (Duration t{0}; t < span; t += 4ms) {
      clock_.advance(4ms);
      daemon_->stepCamera();
      daemon_->stepTree();
      daemon_->stepControl();
    }
  }

  double jointVelocity() { return daemon_->context().arm().state().velocity.at(0); }

  /// The example camera stamping `lead_ms` off its clock, every frame rejected for it: after
  /// 0.4 s no frame was new, the watchdog faulted giving `reason`, the log has `first_log`, and
  /// the arm is stopped.
  void expectStampsRejected(const std::string& lead_ms, const std::string& reason,
                            const std::string& first_log) {
    make(kJogTree, "", "<param key=\"stamp_lead_ms\" value=\"" + lead_ms + "\"/>",
         "  <rates camera_timeout_s=\"0.2\"/>\n");
    ASSERT_TRUE(daemon_->start().ok);
    run(400ms);
    const DaemonStatus s = daemon_->status();
    EXPECT_EQ(s.frames, 0u);
    EXPECT_GE(s.rejected_frames, 10u);
    EXPECT_EQ(s.mode, DaemonMode::kFaulted);
    ASSERT_FALSE(s.errors.empty());
    EXPECT_EQ(s.errors.back().kind, "camera");
    EXPECT_NE(s.errors.back().message.find(reason), std::string::npos) << s.errors.back().message;
    EXPECT_NE(allLog().find(first_log), std::string::npos) << allLog();
    expectArmStopsWithin(100ms);
  }
  void expectArmStopsWithin(Duration span) {
    run(span);
    const auto s = daemon_->context().arm().state();
    for (double v : s.velocity) EXPECT_EQ(v, 0.0);
    const auto a = daemon_->context().arm().activity();
    EXPECT_TRUE(a == drivers::ArmActivity::kIdle || a == drivers::ArmActivity::kFaulted)
        << drivers::toString(a);
  }
  std::string allLog() {
    std::string out;
    for (const auto& l : daemon_->logger().recent(1000)) out += l + "\n";
    return out;
  }
  const NodeStatusInfo* node(const DaemonStatus& s, const std::string& path) {
    for (const auto& n : s.nodes) {
      if (n.path == path) return &n;
    }
    return nullptr;
  }

  std::filesystem::path dir_;
  std::filesystem::path tree_file_;
  ManualClock clock_{Timestamp{1'000'000'000}};
  DaemonConfig config_;
  std::unique_ptr<Daemon> daemon_;
};

TEST_F(DaemonTest, StartsIdleAndDoesNotTick) {
  make(kJogTree);
  run(100ms);
  const DaemonStatus s = daemon_->status();
  EXPECT_EQ(s.mode, DaemonMode::kIdle);
  EXPECT_EQ(s.tree_id, "Jog");
  EXPECT_EQ(s.ticks, 0u);
  EXPECT_GT(s.frames, 0u);  // the camera thread runs regardless
  EXPECT_EQ(jointVelocity(), 0.0);
}

TEST_F(DaemonTest, RunningTreeDrivesTheArmAndStopHaltsIt) {
  make(kJogTree);
  ASSERT_TRUE(daemon_->start().ok);
  run(300ms);
  EXPECT_NEAR(jointVelocity(), 0.5, 1e-9);  // ramped up at 4 rad/s^2 within 0.125 s
  DaemonStatus s = daemon_->status();
  EXPECT_EQ(s.mode, DaemonMode::kRunning);
  ASSERT_NE(node(s, "Jog/JogJoint"), nullptr);
  EXPECT_EQ(node(s, "Jog/JogJoint")->status, bt::NodeStatus::Running);
  ASSERT_TRUE(s.command.has_value());
  EXPECT_EQ(s.command->at(0), 0.5);

  ASSERT_TRUE(daemon_->stop().ok);
  s = daemon_->status();
  EXPECT_EQ(s.mode, DaemonMode::kIdle);
  EXPECT_EQ(node(s, "Jog/JogJoint")->status, bt::NodeStatus::Idle);
  EXPECT_FALSE(s.command.has_value());
  expectArmStopsWithin(200ms);
}

TEST_F(DaemonTest, CommandNotRefreshedStopsTheArm) {
  make(kSleepTree);
  ASSERT_TRUE(daemon_->start().ok);
  daemon_->context().commandJointVelocity({0.3, 0, 0, 0, 0, 0});
  run(60ms);
  EXPECT_GT(jointVelocity(), 0.1);
  // command_timeout is 0.1 s: the control loop drops the stale command and stops the arm.
  run(100ms);
  EXPECT_FALSE(daemon_->status().command.has_value());
  expectArmStopsWithin(200ms);
  EXPECT_NE(allLog().find("velocity command expired; arm stopped"), std::string::npos);
  EXPECT_EQ(daemon_->status().mode, DaemonMode::kRunning);  // not a fault
}

TEST_F(DaemonTest, NodeExceptionStopsArmAndNamesTheNode) {
  make(treeXml("Thrower",
               "    <ReactiveSequence>\n      <ThrowAfter after=\"40\"/>\n"
               "      <JogJoint joint=\"0\" velocity=\"0.5\"/>\n    </ReactiveSequence>"));
  ASSERT_TRUE(daemon_->start().ok);
  run(400ms);  // 50 Hz would be 20 ticks; stepped every 4 ms this is 100 ticks
  const DaemonStatus s = daemon_->status();
  EXPECT_EQ(s.mode, DaemonMode::kFaulted);
  ASSERT_FALSE(s.errors.empty());
  EXPECT_EQ(s.errors.back().kind, "node");
  EXPECT_EQ(s.errors.back().node, "Thrower/ReactiveSequence/ThrowAfter");
  EXPECT_NE(s.errors.back().message.find("deliberate failure on tick 40"), std::string::npos);
  ASSERT_TRUE(s.last_result.has_value());
  EXPECT_EQ(*s.last_result, bt::NodeStatus::Failure);
  for (const auto& n : s.nodes) EXPECT_EQ(n.status, bt::NodeStatus::Idle) << n.path;
  EXPECT_NE(allLog().find("node fault: Thrower/ReactiveSequence/ThrowAfter: deliberate failure"),
            std::string::npos);
  expectArmStopsWithin(200ms);
  // The daemon stays up: a new start is accepted.
  EXPECT_TRUE(daemon_->start().ok);
}

TEST_F(DaemonTest, ArmFaultStopsArmAndHaltsTree) {
  make(kJogTree, "<param key=\"max_position\" value=\"0.05\"/>");
  ASSERT_TRUE(daemon_->start().ok);
  run(400ms);
  const DaemonStatus s = daemon_->status();
  EXPECT_EQ(s.mode, DaemonMode::kFaulted);
  ASSERT_FALSE(s.errors.empty());
  EXPECT_EQ(s.errors.back().kind, "arm");
  EXPECT_NE(s.errors.back().message.find("joint_limit"), std::string::npos)
      << s.errors.back().message;
  EXPECT_NE(s.arm_fault.find("upper limit"), std::string::npos) << s.arm_fault;
  EXPECT_EQ(node(s, "Jog/JogJoint")->status, bt::NodeStatus::Idle);
  EXPECT_FALSE(s.command.has_value());
  expectArmStopsWithin(100ms);
}

TEST_F(DaemonTest, SilentCameraStopsArmAndHaltsTree) {
  make(kJogTree, "", "<param key=\"freeze_after\" value=\"3\"/>",
       "  <rates camera_timeout_s=\"0.2\"/>\n");
  ASSERT_TRUE(daemon_->start().ok);
  run(150ms);
  EXPECT_EQ(daemon_->status().mode, DaemonMode::kRunning);
  EXPECT_GT(jointVelocity(), 0.0);
  run(250ms);
  const DaemonStatus s = daemon_->status();
  EXPECT_EQ(s.mode, DaemonMode::kFaulted);
  ASSERT_FALSE(s.errors.empty());
  EXPECT_EQ(s.errors.back().kind, "camera");
  EXPECT_NE(s.errors.back().message.find("(camera_timeout_s 0.200 s)"), std::string::npos)
      << s.errors.back().message;
  EXPECT_EQ(s.frames, 3u);
  EXPECT_EQ(node(s, "Jog/JogJoint")->status, bt::NodeStatus::Idle);
  expectArmStopsWithin(200ms);
}

TEST_F(DaemonTest, CameraResendingOnePictureUnderNewNumbersStopsArmAndFaults) {
  // Frames 3, 4, ... arrive with new numbers and stamps but the picture of frame 2: they are
  // not new, so the watchdog ends the jog as for a frozen camera.
  make(kJogTree, "", "<param key=\"repeat_after\" value=\"3\"/>",
       "  <rates camera_timeout_s=\"0.2\"/>\n");
  ASSERT_TRUE(daemon_->start().ok);
  run(150ms);
  EXPECT_EQ(daemon_->status().mode, DaemonMode::kRunning);
  EXPECT_GT(jointVelocity(), 0.0);
  EXPECT_GE(daemon_->status().rejected_frames, 1u);
  run(250ms);
  const DaemonStatus s = daemon_->status();
  EXPECT_EQ(s.mode, DaemonMode::kFaulted);
  ASSERT_FALSE(s.errors.empty());
  EXPECT_EQ(s.errors.back().kind, "camera");
  EXPECT_NE(s.errors.back().message.find("the camera re-sends one picture under new frame "
                                         "numbers"),
            std::string::npos)
      << s.errors.back().message;
  EXPECT_EQ(s.frames, 3u);
  EXPECT_EQ(s.observation.sequence, 2u);  // the last new frame's observation, going stale
  EXPECT_GE(s.rejected_frames, 9u);       // frames 3..11 by 400 ms at 30 Hz
  EXPECT_NE(allLog().find("sent the picture of frame 2 again as frame 3"), std::string::npos)
      << allLog();
  EXPECT_EQ(node(s, "Jog/JogJoint")->status, bt::NodeStatus::Idle);
  expectArmStopsWithin(200ms);
}

TEST_F(DaemonTest, FramesStampedAheadOfTheDaemonClockAreNotNewAndTheWatchdogSaysWhy) {
  // A driver stamping with its own clock, 5 s ahead (frame 0, acquired at 1.000 s, is grabbed
  // at 1.004 s): believed, such a stamp would keep the last spot fresh for 5 s after the camera
  // froze.
  expectStampsRejected("5000", "the camera stamps its frames ahead of the daemon's clock",
                       "stamped frame 0 4.996 s ahead of the daemon's clock");
}

TEST_F(DaemonTest, FramesArrivingLaterThanTheCameraTimeoutAfterTheirStampsAreNotNew) {
  // A driver whose clock lags 2 s: every spot would be stale on arrival, the arm would never
  // move, and nothing would say why. The watchdog says why.
  expectStampsRejected("-2000",
                       "the camera's frames arrive later than camera_timeout_s after their stamps",
                       "delivered frame 0 2.004 s after its stamp (camera_timeout_s 0.200 s)");
}

// The camera's mode is in the log at its first frame, with a warning for a mode that shows
// the spot larger than the detectors were built for (perception/README.md, "Camera modes").
TEST_F(DaemonTest, LogsTheCameraModeAndWarnsOfOneTheDetectorsWereNotBuiltFor) {
  make(kSleepTree);
  run(100ms);
  EXPECT_NE(allLog().find("camera: 640x480 frames, focal length 615 x 615 px"), std::string::npos)
      << allLog();
  EXPECT_EQ(allLog().find("the spot detectors were built for"), std::string::npos) << allLog();
  const auto logged_once = [&](const std::string& text) {
    const std::string log = allLog();
    const std::size_t first = log.find(text);
    return first != std::string::npos && log.find(text, first + 1) == std::string::npos;
  };
  EXPECT_TRUE(logged_once("camera: 640x480")) << allLog();

  make(kSleepTree, "",
       "<param key=\"width\" value=\"1280\"/><param key=\"height\" value=\"720\"/>");
  run(100ms);
  EXPECT_TRUE(
      logged_once("camera: 1280x720 frames, focal length 1230 x 922.5 px: the spot "
                  "detectors were built for 640x480 at 615 px"))
      << allLog();
  EXPECT_NE(allLog().find("a 640x480 or 848x480 mode is better"), std::string::npos) << allLog();
}

TEST_F(DaemonTest, LogsTheCameraExposureAndWarnsWhenThePicturesClip) {
  const auto count = [&](const std::string& text) {
    const std::string log = allLog();
    int n = 0;
    for (std::size_t at = log.find(text); at != std::string::npos; at = log.find(text, at + 1)) {
      ++n;
    }
    return n;
  };
  make(kSleepTree);  // the example pattern's gradient tops out at 200 (199 where it is read)
  run(100ms);
  EXPECT_EQ(count("camera exposure: the brightest 2 % of the picture reach level 199 of 255 (the "
                  "detectors are built for white paper near 218; perception/README.md, \"Camera "
                  "exposure\")"),
            1)
      << allLog();
  EXPECT_EQ(count("lower the colour camera's exposure"), 0) << allLog();

  // A picture whose brightest parts clip: one warning, however long it stays so (the check
  // comes every 10 s).
  make(kSleepTree, "", "<param key=\"max_level\" value=\"255\"/>");
  run(25s);
  EXPECT_EQ(count("camera exposure: the brightest 2 % of the picture reach level 25"), 1)
      << allLog();
  EXPECT_EQ(count(": white and pale things are at the white level, where a spot on them cannot "
                  "show; lower the colour camera's exposure (the detectors are built for white "
                  "paper near 218"),
            1)
      << allLog();
}

TEST_F(DaemonTest, EStopRefusesStartUntilReset) {
  make(kJogTree);
  ASSERT_TRUE(daemon_->start().ok);
  run(200ms);
  ASSERT_GT(jointVelocity(), 0.0);
  ASSERT_TRUE(daemon_->estop().ok);
  EXPECT_NE(daemon_->context().arm().activity(), drivers::ArmActivity::kVelocity);
  const ActionResult refused = daemon_->start();
  EXPECT_FALSE(refused.ok);
  EXPECT_EQ(refused.message, "emergency stop engaged: POST /reset first");
  expectArmStopsWithin(200ms);
  EXPECT_EQ(daemon_->status().mode, DaemonMode::kEStopped);
  ASSERT_TRUE(daemon_->reset().ok);
  EXPECT_EQ(daemon_->status().mode, DaemonMode::kIdle);
  EXPECT_TRUE(daemon_->start().ok);
  run(100ms);
  EXPECT_GT(jointVelocity(), 0.0);
}

TEST_F(DaemonTest, HotReloadKeepsOldTreeOnInvalidFileAndSwapsValidOne) {
  make(kJogTree);
  ASSERT_TRUE(daemon_->start().ok);
  run(200ms);
  ASSERT_NEAR(jointVelocity(), 0.5, 1e-9);

  // Line 3 names a node that does not exist.
  writeFile(tree_file_, treeXml("Broken", "    <NoSuchNode/>"), 5);
  run(600ms);  // one poll period (0.5 s) and a bit
  DaemonStatus s = daemon_->status();
  EXPECT_FALSE(s.last_reload_ok);
  ASSERT_FALSE(s.last_reload_diagnostics.empty());
  EXPECT_NE(s.last_reload_diagnostics.front().find(tree_file_.string() + ":3: error:"),
            std::string::npos)
      << s.last_reload_diagnostics.front();
  EXPECT_NE(allLog().find(tree_file_.string() + ":3: error:"), std::string::npos);
  EXPECT_EQ(s.tree_id, "Jog");  // the old tree, untouched and still running
  EXPECT_EQ(s.mode, DaemonMode::kRunning);
  EXPECT_EQ(node(s, "Jog/JogJoint")->status, bt::NodeStatus::Running);
  EXPECT_NEAR(jointVelocity(), 0.5, 1e-9);

  writeFile(tree_file_, kSleepTree, 10);
  run(600ms);
  s = daemon_->status();
  EXPECT_TRUE(s.last_reload_ok);
  EXPECT_EQ(s.tree_id, "Sleeper");
  EXPECT_EQ(s.mode, DaemonMode::kRunning);
  ASSERT_NE(node(s, "Sleeper/Sleep"), nullptr);
  EXPECT_EQ(node(s, "Sleeper/Sleep")->status, bt::NodeStatus::Running);
  EXPECT_NE(allLog().find("tree 'Sleeper' loaded from " + tree_file_.string()), std::string::npos);
  expectArmStopsWithin(200ms);  // the old tree's motion was stopped at the swap
}

TEST_F(DaemonTest, HotReloadFollowsIncludedFiles) {
  const auto included = dir_ / "sub.xml";
  writeFile(included,
            "<root BTCPP_format=\"4\">\n  <BehaviorTree ID=\"Sub\">\n"
            "    <Sleep msec=\"100000\"/>\n  </BehaviorTree>\n</root>\n");
  make(
      "<root BTCPP_format=\"4\" main_tree_to_execute=\"Main\">\n"
      "  <include path=\"sub.xml\"/>\n"
      "  <BehaviorTree ID=\"Main\">\n    <SubTree ID=\"Sub\"/>\n  </BehaviorTree>\n</root>\n");
  ASSERT_TRUE(daemon_->start().ok);
  run(100ms);
  ASSERT_NE(node(daemon_->status(), "Main/Sub/Sleep"), nullptr);

  // An invalid include is reported with its own file and line; the running tree is kept.
  writeFile(included,
            "<root BTCPP_format=\"4\">\n  <BehaviorTree ID=\"Sub\">\n"
            "    <NoSuchNode/>\n  </BehaviorTree>\n</root>\n",
            5);
  run(600ms);
  DaemonStatus s = daemon_->status();
  EXPECT_FALSE(s.last_reload_ok);
  ASSERT_FALSE(s.last_reload_diagnostics.empty());
  EXPECT_NE(s.last_reload_diagnostics.front().find("sub.xml:3: error:"), std::string::npos)
      << s.last_reload_diagnostics.front();
  EXPECT_NE(node(s, "Main/Sub/Sleep"), nullptr);
  EXPECT_EQ(s.mode, DaemonMode::kRunning);

  // A valid change of the include alone replaces the tree.
  writeFile(
      included,
      "<root BTCPP_format=\"4\">\n  <BehaviorTree ID=\"Sub\">\n"
      "    <KeepRunningUntilFailure>\n      <AlwaysSuccess/>\n    </KeepRunningUntilFailure>\n"
      "  </BehaviorTree>\n</root>\n",
      10);
  run(600ms);
  s = daemon_->status();
  EXPECT_TRUE(s.last_reload_ok);
  EXPECT_EQ(node(s, "Main/Sub/Sleep"), nullptr);
  EXPECT_NE(node(s, "Main/Sub/KeepRunningUntilFailure"), nullptr);
  EXPECT_NE(allLog().find("included file"), std::string::npos);
}

TEST_F(DaemonTest, LoadTreeTextValidatesFirst) {
  make(kSleepTree);
  const ActionResult bad = daemon_->loadTreeText(
      "<root BTCPP_format=\"4\"><BehaviorTree ID=\"X\">"
      "<Sleep/></BehaviorTree></root>",
      "<api>");
  EXPECT_FALSE(bad.ok);
  ASSERT_FALSE(bad.diagnostics.empty());
  EXPECT_EQ(bad.diagnostics.front().rfind("<api>:1: error:", 0), 0u) << bad.diagnostics.front();
  EXPECT_EQ(daemon_->status().tree_id, "Sleeper");
  const ActionResult good = daemon_->loadTreeText(kJogTree);
  EXPECT_TRUE(good.ok) << good.message;
  EXPECT_EQ(daemon_->status().tree_id, "Jog");
  EXPECT_TRUE(daemon_->status().tree_file.empty());  // text stops the file watching
}

TEST_F(DaemonTest, ConfigMainTreeAppliesToTheConfiguredFileOnly) {
  tree_file_ = dir_ / "two.xml";
  writeFile(tree_file_,
            "<root BTCPP_format=\"4\" main_tree_to_execute=\"First\">\n"
            "  <BehaviorTree ID=\"First\"><AlwaysSuccess/></BehaviorTree>\n"
            "  <BehaviorTree ID=\"Second\"><Sleep msec=\"1000\"/></BehaviorTree>\n</root>\n");
  std::string xml = configXml(tree_file_);
  xml.replace(xml.find("\"/>", xml.find("<tree ")), 3, "\" main_tree=\"Second\"/>");
  config_ = parseDaemonConfig(xml, "test.xml", dir_);
  EXPECT_EQ(config_.main_tree, "Second");
  daemon_ = std::make_unique<Daemon>(config_, DeviceSources().create(config_, clock_), clock_,
                                     test::makeTestRegistry);
  EXPECT_EQ(daemon_->status().tree_id, "Second");
  // A tree sent over the API runs the tree it names itself.
  ASSERT_TRUE(daemon_->loadTreeText(kJogTree).ok);
  EXPECT_EQ(daemon_->status().tree_id, "Jog");
}

TEST_F(DaemonTest, LayoutReloadReportsInvalidFile) {
  const auto layout = dir_ / "layout.xml";
  const std::string one_button =
      "<keyboard name=\"k\">\n  <pose x=\"0.45\" y=\"0.5\" z=\"0\"/>\n"
      "  <button name=\"a\" x=\"0\" y=\"0\" width=\"0.1\" height=\"0.1\"/>\n</keyboard>\n";
  writeFile(layout, one_button);
  make(kSleepTree, "", "", "  <keyboard_layout file=\"" + layout.string() + "\"/>\n");
  ASSERT_NE(daemon_->context().keyboardLayout(), nullptr);
  EXPECT_NE(daemon_->context().keyboardLayout()->find("a"), nullptr);
  // Well-formed XML, but a button without its centre.
  writeFile(layout,
            "<keyboard name=\"k\">\n  <pose x=\"0\" y=\"0\" z=\"0\"/>\n  <button "
            "name=\"b\"/>\n</keyboard>\n",
            5);
  run(600ms);
  DaemonStatus s = daemon_->status();
  EXPECT_FALSE(s.last_reload_ok);
  ASSERT_FALSE(s.last_reload_diagnostics.empty());
  EXPECT_EQ(s.last_reload_diagnostics.front().rfind(layout.string() + ":", 0), 0u);
  EXPECT_EQ(s.layout_version, 0u);
  EXPECT_NE(daemon_->context().keyboardLayout()->find("a"), nullptr);  // the old one is kept
  std::string renamed = one_button;
  renamed.replace(renamed.find("name=\"a\""), 8, "name=\"c\"");
  writeFile(layout, renamed, 10);
  run(600ms);
  EXPECT_EQ(daemon_->status().layout_version, 1u);
  EXPECT_NE(daemon_->context().keyboardLayout()->find("c"), nullptr);
}

TEST_F(DaemonTest, RunLogHasOneJsonLinePerPeriod) {
  make(kJogTree, "", "", "  <run_log file=\"run.jsonl\"/>\n");
  ASSERT_TRUE(daemon_->start().ok);
  run(1000ms);
  daemon_->shutdown();
  std::ifstream in(dir_ / "run.jsonl");
  std::string line;
  int lines = 0;
  std::string last;
  while (std::getline(in, line)) {
    ++lines;
    last = line;
  }
  EXPECT_GE(lines, 10);
  EXPECT_LE(lines, 11);
  EXPECT_NE(last.find("\"joint_velocity\":[0.5,0.0,0.0,0.0,0.0,0.0]"), std::string::npos) << last;
  EXPECT_NE(last.find("\"gripper\":{\"effort\":"), std::string::npos) << last;
  EXPECT_NE(last.find("\"spot\":null"), std::string::npos) << last;
}

TEST_F(DaemonTest, ThreadsRunAndStopCleanly) {
  make(kJogTree);
  ASSERT_TRUE(daemon_->start().ok);
  daemon_->startThreads();
  // The threads wait on the ManualClock: advance it from here, bounded in wall time.
  for (int i = 0; i < 2000 && daemon_->status().ticks < 5; ++i) {
    clock_.advance(2ms);
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  EXPECT_GE(daemon_->status().ticks, 5u);
  daemon_->shutdown();
  EXPECT_EQ(daemon_->status().mode, DaemonMode::kIdle);
  EXPECT_NE(daemon_->context().arm().activity(), drivers::ArmActivity::kVelocity);
}

// <record>: the frames the daemon uses go to a recording, written beside the loops. A folder
// that holds a recording already is a config error at start.
TEST_F(DaemonTest, RecordsTheCameraFramesItUses) {
  const auto rec = dir_ / "recording";
  make(kSleepTree, "", "", "  <record dir=\"" + rec.string() + "\" png_compression=\"0\"/>\n");
  EXPECT_NE(allLog().find("recording the camera frames to " + rec.string()), std::string::npos)
      << allLog();
  ASSERT_TRUE(daemon_->start().ok);
  for (int i = 0; i < 25; ++i) {
    run(40ms);
    std::this_thread::sleep_for(2ms);  // the writer is a thread of its own: let it take some
  }
  const std::uint64_t used = daemon_->status().frames;
  EXPECT_GE(used, 10u);
  daemon_->stop();
  daemon_.reset();  // writes the frame under way
  const drivers::Recording r = drivers::Recording::open(rec);
  EXPECT_GE(r.frameCount(), 1u);
  EXPECT_LE(r.frameCount(), used);
  for (std::size_t i = 1; i < r.frameCount(); ++i) {
    EXPECT_GT(r.frame(i).sequence, r.frame(i - 1).sequence);
  }
  r.verify();

  config_ = parseDaemonConfig(
      configXml(tree_file_, "", "", "  <record dir=\"" + rec.string() + "\"/>\n"), "test.xml",
      dir_);
  config_.file = "test.xml";
  try {
    Daemon again(config_, DeviceSources().create(config_, clock_), clock_,
                 test::makeTestRegistry);
    FAIL() << "a folder that holds a recording was accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("test.xml:8: error: cannot record the camera frames: "),
              std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find(rec.string()), std::string::npos) << e.what();
  }
}

TEST(DeviceSourcesTest, UnknownSourceNamesTheKnownOnes) {
  DaemonConfig config = parseDaemonConfig(
      "<laserbt_daemon>\n<devices>\n<camera source=\"sim\"/>\n<arm source=\"sim\"/>\n</devices>\n"
      "<tree file=\"t.xml\"/>\n</laserbt_daemon>\n",
      "cfg.xml", "/tmp");
  config.file = "cfg.xml";
  ManualClock clock;
  try {
    DeviceSources().create(config, clock);
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "cfg.xml:3: error: no camera source 'sim' (known: plugin)");
  }
}

TEST(DeviceSourcesTest, PluginFactoryErrorNamesLine) {
  DaemonConfig config = parseDaemonConfig(
      std::string("<laserbt_daemon>\n<devices>\n<camera library=\"") + LASERBT_EXAMPLE_PLUGIN +
          "\"/>\n<arm library=\"" + LASERBT_EXAMPLE_PLUGIN +
          "\">\n<param key=\"max_velocty\" value=\"1\"/>\n</arm>\n</devices>\n"
          "<tree file=\"t.xml\"/>\n</laserbt_daemon>\n",
      "cfg.xml", "/tmp");
  config.file = "cfg.xml";
  ManualClock clock;
  try {
    DeviceSources().create(config, clock);
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind("cfg.xml:4: error: cannot create the arm: ", 0), 0u) << what;
    EXPECT_NE(what.find("unknown parameter 'max_velocty'"), std::string::npos) << what;
  }
}

}  // namespace
}  // namespace laserbt::daemon
