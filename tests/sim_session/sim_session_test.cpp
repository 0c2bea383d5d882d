#include "apps/sim/sim_session.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>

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
