// The daemon's frame processor: the detector named in the config and the gate it sets reach
// the perception pipeline (apps/daemon/perception_processor.h).
#include "apps/daemon/perception_processor.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <stdexcept>
#include <string>
#include <vector>

#include "perception/spot_detector.h"
#include "tests/perception/synthetic_images.h"

namespace laserbt::daemon {
namespace {

using std::chrono::milliseconds;

// A steady spot: the same image in every frame (new sequence number and stamp each time).
drivers::RgbdFrame spotFrame(std::uint64_t seq) {
  drivers::RgbdFrame f;
  f.color = perception::testing::uniformImage(640, 480, 90, 100, 110);
  perception::testing::addNoise(f.color, 3, 17);
  perception::testing::drawLaserSpot(f.color, 350.0, 210.0);
  f.depth = {640, 480, std::vector<std::uint16_t>(640 * 480, 900)};
  f.stamp = milliseconds(33 * static_cast<int>(seq));
  f.sequence = seq;
  return f;
}

// Whether the processor reports a spot after three frames of a steady one.
bool spotAfterThreeFrames(const std::string& detector, double gate) {
  perception::SpotPipelineParams params;
  params.gate.min_confidence = gate;
  auto processor = makePerceptionProcessor(detector, Eigen::Isometry3d::Identity(), params);
  perception::SpotObservation o;
  for (std::uint64_t seq = 1; seq <= 3; ++seq) o = processor->process(spotFrame(seq));
  return o.present;
}

TEST(PerceptionProcessor, TheConfiguredGateDecidesWhetherTheSpotPasses) {
  // The detector's own confidence on this frame, then gates just below and just above it.
  auto detector = perception::makeSpotDetector("classical");
  std::vector<perception::SpotCandidate> c;
  ASSERT_EQ(detector->detect(spotFrame(1).color, c), perception::DetectStatus::kOk);
  ASSERT_FALSE(c.empty());
  const double confidence = c.front().confidence;
  ASSERT_GT(confidence, 0.1);
  ASSERT_LT(confidence, 0.99);
  EXPECT_TRUE(spotAfterThreeFrames("classical", confidence - 0.05));
  EXPECT_FALSE(spotAfterThreeFrames("classical", std::min(1.0, confidence + 0.01)));
}

TEST(PerceptionProcessor, ASpotThatNeverMovesIsDroppedUnlessTheSteadyFilterIsOff) {
  // spotFrame() is the same picture every time: a frozen image under fresh stamps, or a light.
  auto detector = perception::makeSpotDetector("classical");
  std::vector<perception::SpotCandidate> c;
  ASSERT_EQ(detector->detect(spotFrame(1).color, c), perception::DetectStatus::kOk);
  ASSERT_FALSE(c.empty());
  const double gate = c.front().confidence - 0.05;
  auto count = [&](const perception::SteadyLightParams& steady) {
    perception::SpotPipelineParams params;
    params.gate.min_confidence = gate;
    params.steady = steady;
    auto processor = makePerceptionProcessor("classical", Eigen::Isometry3d::Identity(), params);
    int present = 0;
    for (std::uint64_t seq = 1; seq <= 30; ++seq)
      present += processor->process(spotFrame(seq)).present;
    return present;
  };
  // Frames come every 33 ms from 33 ms. Confirmed at the second frame; dropped once it has been
  // steady for 0.5 s, from frame 17 (561 ms) on: present in frames 2..16.
  EXPECT_EQ(count({}), 15);
  EXPECT_EQ(count(perception::SteadyLightParams{.steady_for_s = 0.0}), 29);
  EXPECT_EQ(count(perception::SteadyLightParams{.steady_for_s = 0.2}), 6);  // frames 2..7
}

TEST(PerceptionProcessor, TheConfigsSettingsReachThePipeline) {
  DaemonConfig config;
  config.spot_gate = 0.7;
  config.steady.steady_for_s = 0.8;
  config.steady.steady_px = 0.2;
  config.split_rise_m = 0.25;
  config.up = Eigen::Vector3d(0, 0, -1);
  const perception::SpotPipelineParams p = spotPathParams(config);
  EXPECT_EQ(p.gate.min_confidence, 0.7);
  EXPECT_EQ(p.steady.steady_for_s, 0.8);
  EXPECT_EQ(p.steady.steady_px, 0.2);
  EXPECT_EQ(p.split_rise_m, 0.25);
  EXPECT_EQ(p.up, Eigen::Vector3d(0, 0, -1));
  // The rest are the pipeline's own defaults.
  EXPECT_EQ(p.max_age_s, perception::SpotPipelineParams{}.max_age_s);
  EXPECT_EQ(p.gate.gate_radius_px, perception::TemporalGateParams{}.gate_radius_px);
}

TEST(PerceptionProcessor, UnknownDetectorIsNamed) {
  try {
    makePerceptionProcessor("no_such_detector", Eigen::Isometry3d::Identity());
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("no_such_detector"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace laserbt::daemon
