#include "apps/sim/sim_session.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>

#include "drivers/recording.h"
#include "motion/robot_model.h"

namespace laserbt::apps::sim {
namespace {

using namespace std::chrono_literals;
namespace world = drivers::sim::world;

const std::filesystem::path kData = LASERBT_TEST_DATA;

SimSessionOptions idleOptions(std::uint64_t seed = 1) {
  SimSessionOptions o;
  o.tree_file = kData / "idle_tree.xml";
  o.seed = seed;
  return o;
}

TEST(SimSessionTest, FastModeDeliversFramesAndTheSpotWhereTheUserPoints) {
  SimSession s(idleOptions());
  const Eigen::Vector3d target(0.5, -0.1, 0.0);
  s.world().user().turnTo(world::UserTarget::toward(target), s.now());
  s.advance(3s);
  const daemon::DaemonStatus st = s.daemon().status();
  EXPECT_EQ(st.mode, daemon::DaemonMode::kRunning);
  EXPECT_NEAR(static_cast<double>(st.frames), 90.0, 2.0);  // 30 Hz
  ASSERT_TRUE(st.observation.present);
  EXPECT_LT((st.observation.point - target).norm(), 0.02);  // tremor and 2 mm noise
  EXPECT_EQ(st.observation.stamp.count() / 1000000, s.now().count() / 1000000 - 0)
      << "the newest observation is from the newest frame";
}

TEST(SimSessionTest, LookingAwayGivesNoSpot) {
  SimSession s(idleOptions());
  s.world().user().turnTo(world::UserTarget::lookAway(), s.now());
  s.advance(3s);
  EXPECT_FALSE(s.daemon().status().observation.present);
}

TEST(SimSessionTest, SameSeedSameRun) {
  auto run = [](std::uint64_t seed) {
    SimSession s(idleOptions(seed));
    s.world().user().turnTo(world::UserTarget::toward({0.4, 0.1, 0.0}), s.now());
    s.advance(2s);
    return s.daemon().status().observation.point;
  };
  EXPECT_EQ(run(7), run(7));
  EXPECT_NE(run(7), run(8));
}

TEST(SimSessionTest, WorldToolPoseIsTheModelsForwardKinematics) {
  SimSession s(idleOptions());
  s.advance(100ms);
  const daemon::DaemonStatus st = s.daemon().status();
  ASSERT_EQ(st.joints.position.size(), 6u);
  const motion::JointVector q = Eigen::Map<const motion::JointVector>(st.joints.position.data());
  const Eigen::Isometry3d expected = s.robotModel().toolPose(q);
  EXPECT_LT((s.world().armGeometry().X_BaseTool.translation() - expected.translation()).norm(),
            1e-6);
  EXPECT_FALSE(s.world().armGeometry().links.empty());
}

TEST(SimSessionTest, FrozenCameraFaultsTheRunningDaemonAndStopsTheArm) {
  SimSession s(idleOptions());
  s.advance(1s);
  s.world().camera().freeze(true);
  s.advance(1s);  // camera_timeout 0.5 s
  const daemon::DaemonStatus st = s.daemon().status();
  EXPECT_EQ(st.mode, daemon::DaemonMode::kFaulted);
  ASSERT_FALSE(st.errors.empty());
  EXPECT_EQ(st.errors.back().kind, "camera");
  EXPECT_NE(st.arm_activity, "moving");
}

TEST(SimSessionTest, RunLogHasToolPoseGripperAndSpot) {
  const auto log = std::filesystem::temp_directory_path() / "laserbt_sim_session_run.jsonl";
  std::filesystem::remove(log);
  {
    SimSessionOptions o = idleOptions();
    o.run_log = log;
    SimSession s(o);
    s.world().user().turnTo(world::UserTarget::toward({0.5, 0.0, 0.0}), s.now());
    s.advance(2s);
  }
  std::ifstream in(log);
  std::string line, last;
  int lines = 0;
  while (std::getline(in, line)) {
    last = line;
    ++lines;
  }
  EXPECT_NEAR(lines, 20, 1);  // every 0.1 s
  const nlohmann::json j = nlohmann::json::parse(last);
  ASSERT_TRUE(j["tool"].is_object());
  EXPECT_EQ(j["tool"]["position"].size(), 3u);
  EXPECT_EQ(j["tool"]["rpy"].size(), 3u);
  EXPECT_NEAR(j["tool"]["position"][2].get<double>(), 0.3, 0.01);  // the home pose
  EXPECT_TRUE(j["gripper"].is_object());
  EXPECT_TRUE(j["gripper"].contains("holding"));
  EXPECT_TRUE(j["spot"].is_object());
  EXPECT_TRUE(j.contains("active"));
  EXPECT_TRUE(j.contains("target"));
  std::filesystem::remove(log);
}

TEST(SimSessionTest, RenderedModeFindsTheSpotWithThePerceptionPipeline) {
  SimSessionOptions o = idleOptions();
  o.spot_mode = world::SpotMode::kRendered;
  SimSession s(o);
  const Eigen::Vector3d target(0.45, 0.05, 0.0);
  s.world().user().turnTo(world::UserTarget::toward(target), s.now());
  s.advance(1500ms);
  const daemon::DaemonStatus st = s.daemon().status();
  EXPECT_GT(st.frames, 40u);
  ASSERT_TRUE(st.observation.present) << "status " << static_cast<int>(st.observation.status);
  EXPECT_LT((st.observation.point - target).norm(), 0.03);
}

// A config's <perception> reaches rendered mode: its detector is the one built (an unknown name
// is refused), and its gate is the one the spot path applies (no candidate reaches 1.0).
TEST(SimSessionTest, RenderedModeTakesTheDetectorAndSpotPathItIsGiven) {
  SimSessionOptions o = idleOptions();
  o.spot_mode = world::SpotMode::kRendered;
  o.detector = "no_such_detector";
  try {
    SimSession s(o);
    FAIL() << "no exception";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("no_such_detector"), std::string::npos) << e.what();
  }
  o.detector = "classical";
  perception::SpotPipelineParams strict;
  strict.gate.min_confidence = 1.0;
  o.spot_path = strict;
  SimSession s(o);
  s.world().user().turnTo(world::UserTarget::toward({0.45, 0.05, 0.0}), s.now());
  s.advance(1500ms);
  const daemon::DaemonStatus st = s.daemon().status();
  EXPECT_GT(st.frames, 40u);
  EXPECT_FALSE(st.observation.present);
}

// <record>: the frames of the simulated camera go to a recording.
TEST(SimSessionTest, RecordsTheFramesItUses) {
  const auto dir = std::filesystem::temp_directory_path() / "laserbt_sim_session_record";
  std::filesystem::remove_all(dir);
  SimSessionOptions o = idleOptions();
  o.spot_mode = world::SpotMode::kRendered;
  daemon::RecordConfig record;
  record.dir = dir;
  record.png_compression = 0;
  o.record = record;
  std::uint64_t used = 0;
  {
    SimSession s(o);
    for (int i = 0; i < 10; ++i) {
      s.advance(100ms);
      std::this_thread::sleep_for(5ms);  // the writer runs on wall time
    }
    used = s.daemon().status().frames;
  }
  const drivers::Recording r = drivers::Recording::open(dir);
  EXPECT_GE(r.frameCount(), 1u);
  EXPECT_LE(r.frameCount(), used);
  EXPECT_EQ(r.frame(0).color_width, 640);
  std::filesystem::remove_all(dir);
}

TEST(SimSessionTest, BadOptionsAreRefusedWithTheFileName) {
  SimSessionOptions o = idleOptions();
  o.world_file = kData / "no_such_world.xml";
  try {
    SimSession s(o);
    FAIL() << "no exception";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("no_such_world.xml"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace laserbt::apps::sim

namespace laserbt::apps::sim {
namespace {

TEST(SimSessionTest, JogStopsWithinOneControlPeriodOfTheSpotLeavingTheButton) {
  SimSessionOptions o;  // the shipped laser interface tree and paper keyboard
  o.seed = 3;
  SimSession s(o);
  s.world().user().turnTo(world::UserTarget::onButton("z_plus"), s.now());
  const double z0 = s.world().armGeometry().X_BaseTool.translation().z();
  ASSERT_TRUE(s.advanceUntil([&] { return s.daemon().status().active == "TwistJog"; }, 5s));
  s.advance(1s);
  const double z1 = s.world().armGeometry().X_BaseTool.translation().z();
  EXPECT_GT(z1 - z0, 0.015);  // 0.025 m/s for about a second
  EXPECT_EQ(s.daemon().status().arm_activity, "velocity");

  // Look at the table: the first observation off the button must stop the arm in its period.
  s.world().user().turnTo(world::UserTarget::toward({0.5, -0.2, 0.0}), s.now());
  const auto layout = s.daemon().context().keyboardLayout();
  ASSERT_NE(layout, nullptr);
  bool left = false;
  std::string activity_then;
  for (int i = 0; i < 1000 && !left; ++i) {
    s.advance(s.controlPeriod());
    const daemon::DaemonStatus st = s.daemon().status();
    const auto button = st.observation.present ? layout->buttonAt(st.observation.point)
                                               : std::optional<std::string>{};
    if (button != std::optional<std::string>("z_plus")) {
      left = true;
      activity_then = std::string(drivers::toString(s.world().arm().activity()));
    }
  }
  ASSERT_TRUE(left);
  EXPECT_TRUE(activity_then == "stopping" || activity_then == "idle") << activity_then;
}

// Rendered frames through the perception pipeline: a camera that keeps sending its last
// picture under new frame numbers in the middle of a jog must stop the arm as a silent one
// does (the observation goes stale after 0.2 s), and the daemon faults after its camera
// timeout, saying why.
TEST(SimSessionTest, JogStopsWhenTheCameraResendsOnePicture) {
  SimSessionOptions o;
  o.seed = 5;
  o.spot_mode = world::SpotMode::kRendered;
  SimSession s(o);
  s.world().user().turnTo(world::UserTarget::onButton("z_plus"), s.now());
  ASSERT_TRUE(s.advanceUntil([&] { return s.daemon().status().active == "TwistJog"; }, 6s));
  s.advance(300ms);
  ASSERT_EQ(s.world().arm().activity(), drivers::ArmActivity::kVelocity);
  s.world().camera().repeatPicture(true);
  const Timestamp repeated_at = s.now();
  ASSERT_TRUE(s.advanceUntil(
      [&] { return s.world().arm().activity() != drivers::ArmActivity::kVelocity; }, 2s));
  // Stale after max_age (0.2 s) plus a frame and a control period.
  EXPECT_LE(toSeconds(s.now() - repeated_at), 0.3);
  ASSERT_TRUE(
      s.advanceUntil([&] { return s.daemon().status().mode == daemon::DaemonMode::kFaulted; }, 2s));
  const daemon::DaemonStatus st = s.daemon().status();
  ASSERT_FALSE(st.errors.empty());
  EXPECT_EQ(st.errors.back().kind, "camera");
  EXPECT_NE(st.errors.back().message.find("re-sends one picture"), std::string::npos)
      << st.errors.back().message;
  EXPECT_GE(st.rejected_frames, 10u);
  EXPECT_NE(st.arm_activity, "velocity");
}

TEST(SimSessionTest, PlanningFailureIsReportedWithTheNodePathAndTheDaemonStaysUp) {
  const auto tree = std::filesystem::temp_directory_path() / "laserbt_sim_unreachable.xml";
  {
    std::ofstream out(tree);
    out << "<root BTCPP_format=\"4\" main_tree_to_execute=\"Main\">\n"
           "  <BehaviorTree ID=\"Main\">\n"
           "    <KeepRunningUntilFailure>\n      <ForceSuccess>\n"
           "        <PlanAndGo name=\"far_away\" target=\"1.6;0;0.2\"/>\n"
           "      </ForceSuccess>\n    </KeepRunningUntilFailure>\n"
           "  </BehaviorTree>\n</root>\n";
  }
  SimSessionOptions o;
  o.tree_file = tree;
  SimSession s(o);
  s.advance(200ms);
  const daemon::DaemonStatus st = s.daemon().status();
  EXPECT_EQ(st.mode, daemon::DaemonMode::kRunning);
  ASSERT_FALSE(st.errors.empty());
  EXPECT_EQ(st.errors.back().kind, "planning");
  EXPECT_EQ(st.errors.back().node, "Main/KeepRunningUntilFailure/ForceSuccess/far_away");
  EXPECT_NE(st.arm_activity, "trajectory");
  std::filesystem::remove(tree);
}

}  // namespace
}  // namespace laserbt::apps::sim

namespace laserbt::apps::sim {
namespace {

// The daemon's own threads on the world clock while another thread steps the world (what
// `laserbt run` does); run under ThreadSanitizer as well.
TEST(SimSessionTest, RealTimeRunsTheLoopsOnTheirThreads) {
  SimSessionOptions o;
  o.seed = 4;
  SimSession s(o);
  s.world().user().turnTo(world::UserTarget::onButton("z_plus"), s.now());
  s.startRealtime();
  EXPECT_THROW(s.startRealtime(), std::logic_error);
  EXPECT_THROW(s.advance(10ms), std::logic_error);
  std::this_thread::sleep_for(1500ms);
  const daemon::DaemonStatus st = s.daemon().status();
  s.stopRealtime();
  EXPECT_EQ(st.mode, daemon::DaemonMode::kRunning);
  EXPECT_GT(st.frames, 20u);  // 30 Hz for 1.5 s, with slack for a loaded machine
  EXPECT_GT(st.ticks, 20u);
  EXPECT_GT(toSeconds(s.now()), 1.0);
  s.advance(10ms);  // lockstep again once stopped
}

}  // namespace
}  // namespace laserbt::apps::sim
