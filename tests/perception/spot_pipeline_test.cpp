#include "perception/spot_pipeline.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <random>

#include "core/clock.h"
#include "drivers/sim/camera_renderer.h"
#include "drivers/sim/reference_scene.h"
#include "drivers/sim/scene.h"
#include "perception/dwell_tracker.h"
#include "synthetic_images.h"

namespace laserbt::perception {
namespace {

using std::chrono::milliseconds;
using namespace laserbt::perception::testing;

// Test double for the pipeline-logic tests: the brightest pixel, if saturated, is the spot
// (the classical detector's own accuracy is tested in classical_detector_test.cpp).
class BrightestPixelDetector final : public SpotDetector {
 public:
  explicit BrightestPixelDetector(double confidence = 0.9) : confidence_(confidence) {}
  std::string name() const override { return "brightest"; }
  DetectStatus detect(const drivers::ColorImage& img, std::vector<SpotCandidate>& c) override {
    c.clear();
    int best = -1;
    std::size_t at = 0;
    for (std::size_t i = 0; i < img.bgr.size(); i += 3) {
      const int v = img.bgr[i] + img.bgr[i + 1] + img.bgr[i + 2];
      if (v > best) {
        best = v;
        at = i / 3;
      }
    }
    if (best >= 3 * 250) {
      c.push_back({{static_cast<double>(at % img.width), static_cast<double>(at / img.width)},
                   confidence_,
                   2.0});
    }
    return DetectStatus::kOk;
  }

 private:
  double confidence_;
};

std::unique_ptr<SpotDetector> fake() { return std::make_unique<BrightestPixelDetector>(); }

// Counts the detector resets (a detector that learns from the image sequence).
class ResetCountingDetector final : public SpotDetector {
 public:
  explicit ResetCountingDetector(int& resets) : resets_(resets) {}
  std::string name() const override { return "counting"; }
  DetectStatus detect(const drivers::ColorImage&, std::vector<SpotCandidate>& c) override {
    c.clear();
    return DetectStatus::kOk;
  }
  void reset() override { ++resets_; }

 private:
  int& resets_;
};

// Frame k of a 30 Hz stream (stamp 33 k ms, sequence k + 1): `image` over a flat depth of 1 m.
drivers::RgbdFrame streamFrame(drivers::ColorImage image, int k) {
  drivers::RgbdFrame f;
  f.color = std::move(image);
  f.depth = {640, 480, std::vector<std::uint16_t>(640 * 480, 1000)};
  f.stamp = milliseconds(33 * k);
  f.sequence = static_cast<std::uint64_t>(k) + 1;
  return f;
}

// A synthetic frame: grey image with a spot at (u, v) over a flat depth of 1 m.
drivers::RgbdFrame syntheticFrame(double u, double v, bool spot, Timestamp stamp,
                                  std::uint64_t seq) {
  drivers::RgbdFrame f;
  f.color = uniformImage(640, 480, 110, 110, 110);
  if (spot) drawLaserSpot(f.color, u, v);
  f.depth = {640, 480, std::vector<std::uint16_t>(640 * 480, 1000)};
  f.stamp = stamp;
  f.sequence = seq;
  return f;
}

TEST(SpotPipeline, ReportsAConfirmedSpotInTheBaseFrame) {
  SpotPipeline pipeline(fake(), Eigen::Isometry3d::Identity());
  const auto& first = pipeline.process(syntheticFrame(381.5, 240.0, true, milliseconds(0), 1));
  EXPECT_FALSE(first.present);  // one frame is not enough (temporal gate)
  EXPECT_EQ(first.status, SpotStatus::kNoSpot);
  const auto& o = pipeline.process(syntheticFrame(381.5, 240.0, true, milliseconds(33), 2));
  ASSERT_TRUE(o.present);
  EXPECT_EQ(o.status, SpotStatus::kPresent);
  EXPECT_EQ(o.sequence, 2u);
  EXPECT_EQ(o.stamp, milliseconds(33));
  // The test double is accurate to a few pixels on the saturated plateau (3 px = 5 mm here).
  EXPECT_NEAR(o.point.x(), 0.1, 0.005);
  EXPECT_NEAR(o.point.y(), 0.0, 0.005);
  EXPECT_NEAR(o.point.z(), 1.0, 0.001);
}

// A new stream (reset) also starts the detector's memory of earlier images again.
TEST(SpotPipeline, ResetAlsoResetsTheDetector) {
  int resets = 0;
  SpotPipeline pipeline(std::make_unique<ResetCountingDetector>(resets),
                        Eigen::Isometry3d::Identity());
  EXPECT_EQ(resets, 0);
  pipeline.reset();
  pipeline.reset();
  EXPECT_EQ(resets, 2);
}

TEST(SpotPipeline, GateParameterDecidesWhichConfidencesPass) {
  // A 0.7 spot passes the default gate (0.55) and is rejected by a stricter one (0.85), which
  // is what the daemon's <perception gate="..."/> sets.
  const auto spotAfterTwoFrames = [](double gate) {
    SpotPipelineParams params;
    params.gate.min_confidence = gate;
    SpotPipeline pipeline(std::make_unique<BrightestPixelDetector>(0.7),
                          Eigen::Isometry3d::Identity(), params);
    pipeline.process(syntheticFrame(381.5, 240.0, true, milliseconds(0), 1));
    return pipeline.process(syntheticFrame(381.5, 240.0, true, milliseconds(33), 2)).present;
  };
  EXPECT_TRUE(spotAfterTwoFrames(0.55));
  EXPECT_FALSE(spotAfterTwoFrames(0.85));
}

TEST(SpotPipeline, FrozenCameraBecomesNoSpotAfterMaxAge) {
  ManualClock clock;
  SpotPipelineParams params;
  params.max_age_s = 0.2;
  SpotPipeline pipeline(fake(), Eigen::Isometry3d::Identity(), params);
  pipeline.process(syntheticFrame(300, 200, true, clock.now(), 1));
  clock.advance(milliseconds(33));
  pipeline.process(syntheticFrame(300, 200, true, clock.now(), 2));
  ASSERT_TRUE(pipeline.latest(clock.now()).present);
  // The camera freezes: the driver keeps handing out the last frame (same sequence, stamp).
  const drivers::RgbdFrame frozen = syntheticFrame(300, 200, true, clock.now(), 2);
  for (int k = 1; k <= 6; ++k) {  // 198 ms: still within the age
    clock.advance(milliseconds(33));
    pipeline.process(frozen);
    EXPECT_TRUE(pipeline.latest(clock.now()).present) << k;
  }
  clock.advance(milliseconds(3));  // 201 ms after acquisition
  pipeline.process(frozen);
  const SpotObservation o = pipeline.latest(clock.now());
  EXPECT_FALSE(o.present);
  EXPECT_EQ(o.status, SpotStatus::kStale);
  EXPECT_EQ(o.stamp, milliseconds(33));  // the acquisition stamp, never refreshed
}

TEST(SpotPipeline, ResentFrameWithNewSequenceButOldStampStillAges) {
  ManualClock clock;
  SpotPipeline pipeline(fake(), Eigen::Isometry3d::Identity());
  pipeline.process(syntheticFrame(300, 200, true, milliseconds(0), 1));
  pipeline.process(syntheticFrame(300, 200, true, milliseconds(33), 2));
  for (std::uint64_t seq = 3; seq < 20; ++seq) {
    pipeline.process(syntheticFrame(300, 200, true, milliseconds(33), seq));
  }
  EXPECT_EQ(pipeline.latest(milliseconds(300)).status, SpotStatus::kStale);
}

TEST(SpotPipeline, FreshObservationDoesNotBelieveAStampAheadOfTheClock) {
  SpotObservation obs;
  obs.present = true;
  obs.status = SpotStatus::kPresent;
  obs.stamp = milliseconds(1000);
  const Duration max_age = milliseconds(200);
  EXPECT_EQ(freshObservation(obs, milliseconds(1000) - kMaxStampLead, max_age).status,
            SpotStatus::kPresent);
  const SpotObservation ahead =
      freshObservation(obs, milliseconds(1000) - kMaxStampLead - milliseconds(1), max_age);
  EXPECT_EQ(ahead.status, SpotStatus::kStale);
  EXPECT_FALSE(ahead.present);
  EXPECT_EQ(freshObservation(obs, milliseconds(1200), max_age).status, SpotStatus::kPresent);
  EXPECT_EQ(freshObservation(obs, milliseconds(1201), max_age).status, SpotStatus::kStale);
}

TEST(SpotPipeline, NoDepthUnderTheSpotIsReportedNotInvented) {
  SpotPipeline pipeline(fake(), Eigen::Isometry3d::Identity());
  auto f1 = syntheticFrame(300, 200, true, milliseconds(0), 1);
  auto f2 = syntheticFrame(300, 200, true, milliseconds(33), 2);
  for (int v = 180; v < 220; ++v) {
    for (int u = 280; u < 320; ++u) f2.depth.mm[v * 640 + u] = 0;
  }
  pipeline.process(f1);
  const auto& o = pipeline.process(f2);
  EXPECT_FALSE(o.present);
  EXPECT_EQ(o.status, SpotStatus::kNoDepth);
  EXPECT_NEAR(o.pixel.x(), 300.0, 1.0);
}

TEST(SpotPipeline, ReacquisitionStartsAtTheNewPointWithoutGliding) {
  SpotPipeline pipeline(fake(), Eigen::Isometry3d::Identity());
  pipeline.process(syntheticFrame(200, 240, true, milliseconds(0), 1));
  pipeline.process(syntheticFrame(200, 240, true, milliseconds(33), 2));
  for (int k = 3; k < 10; ++k)
    pipeline.process(syntheticFrame(0, 0, false, milliseconds(33 * k), k));
  pipeline.process(syntheticFrame(500, 240, true, milliseconds(330), 10));
  const auto& o = pipeline.process(syntheticFrame(500, 240, true, milliseconds(363), 11));
  ASSERT_TRUE(o.present);
  EXPECT_NEAR(o.point.x(), (500.0 - 320.0) / 615.0, 0.002);
}

// The spot rests on an object 0.6 m away near its outline, the table 1 m away behind: in
// `hidden` frames the depth hole at the spot is so wide that only table pixels are left in the
// window.
drivers::RgbdFrame outlineFrame(bool hidden, Timestamp stamp, std::uint64_t seq) {
  drivers::RgbdFrame f = syntheticFrame(320.0, 240.0, true, stamp, seq);
  for (int v = 0; v < 480; ++v) {
    for (int u = 0; u < 640; ++u) {
      std::uint16_t& d = f.depth.mm[static_cast<std::size_t>(v) * 640 + u];
      if (v >= 236) d = 600;  // the object below the outline, the spot 4 rows inside it
      if (hidden && v >= 236) d = 0;
      if (std::hypot(u - 320.0, v - 240.0) <= 2.5) d = 0;  // the stereo hole at the spot
    }
  }
  return f;
}

TEST(SpotPipeline, AHoleHidingTheSpotsSurfaceIsNoDepthNotAJumpToTheTableBehind) {
  SpotPipeline pipeline(fake(), Eigen::Isometry3d::Identity());
  std::uint64_t seq = 0;
  const auto next = [&](bool hidden) {
    ++seq;
    return pipeline.process(outlineFrame(hidden, milliseconds(33 * seq), seq));
  };
  next(false);
  for (int i = 0; i < 3; ++i) {
    const SpotObservation o = next(false);
    ASSERT_TRUE(o.present);
    EXPECT_NEAR(o.point.z(), 0.6, 0.001);
  }
  // Two frames with only the table in view: no depth, not 1 m.
  for (int i = 0; i < 2; ++i) {
    const SpotObservation o = next(true);
    EXPECT_FALSE(o.present);
    EXPECT_EQ(o.status, SpotStatus::kNoDepth);
  }
  EXPECT_NEAR(next(false).point.z(), 0.6, 0.001);
  // The object taken away: the table holds three frames in a row and is accepted.
  EXPECT_EQ(next(true).status, SpotStatus::kNoDepth);
  EXPECT_EQ(next(true).status, SpotStatus::kNoDepth);
  const SpotObservation moved = next(true);
  ASSERT_TRUE(moved.present);
  EXPECT_GT(moved.point.z(), 0.65);
  const SpotObservation settled = next(true);
  ASSERT_TRUE(settled.present);
  EXPECT_NEAR(settled.point.z(), 1.0, 0.01);
}

TEST(SpotPipeline, SurfaceChangeOfOneFrameIsAcceptedAtOnce) {
  SpotPipelineParams p;
  p.surface_change_frames = 1;
  SpotPipeline pipeline(fake(), Eigen::Isometry3d::Identity(), p);
  pipeline.process(outlineFrame(false, milliseconds(0), 1));
  ASSERT_TRUE(pipeline.process(outlineFrame(false, milliseconds(33), 2)).present);
  EXPECT_TRUE(pipeline.process(outlineFrame(true, milliseconds(66), 3)).present);
}

TEST(SpotPipeline, RejectsBadSetup) {
  try {
    SpotPipeline p(nullptr, Eigen::Isometry3d::Identity());
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "SpotPipeline: detector is null");
  }
  SpotPipelineParams params;
  params.max_age_s = 0.0;
  EXPECT_THROW(SpotPipeline(fake(), Eigen::Isometry3d::Identity(), params), std::invalid_argument);
  params = SpotPipelineParams{};
  params.surface_change_frames = 0;
  EXPECT_THROW(SpotPipeline(fake(), Eigen::Isometry3d::Identity(), params), std::invalid_argument);
  params = SpotPipelineParams{};
  params.surface_jump_px = -1.0;
  EXPECT_THROW(SpotPipeline(fake(), Eigen::Isometry3d::Identity(), params), std::invalid_argument);
  params = SpotPipelineParams{};
  params.split_rise_m = -0.01;
  try {
    SpotPipeline p(fake(), Eigen::Isometry3d::Identity(), params);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "SpotPipeline: split_rise_m must be >= 0, got -0.010000");
  }
  params = SpotPipelineParams{};
  params.up = Eigen::Vector3d::Zero();
  try {
    SpotPipeline p(fake(), Eigen::Isometry3d::Identity(), params);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(),
                 "SpotPipeline: up must be a finite direction, not (0.000000, 0.000000, 0.000000)");
  }
  params.up = Eigen::Vector3d(0.0, std::nan(""), 1.0);
  EXPECT_THROW(SpotPipeline(fake(), Eigen::Isometry3d::Identity(), params), std::invalid_argument);
}

// The expectation: a rendered spot at a known 3D point comes back within 5 mm.
// Regression: a window mean of depth was 6.2 mm off at the far corner (0.7, 0.3, 0), where the
// table is seen at a grazing angle and holes at the spot leave the valid pixels on one side;
// pixelToPoint now intersects the ray with a plane fitted to the window.
// Hands the pipeline the candidates a test sets for each frame.
class ScriptedDetector final : public SpotDetector {
 public:
  std::string name() const override { return "scripted"; }
  DetectStatus detect(const drivers::ColorImage&, std::vector<SpotCandidate>& c) override {
    c = next;
    return DetectStatus::kOk;
  }
  std::vector<SpotCandidate> next;
};

// What a steady LED does without the steady-light filter: the gate follows it as a live track,
// and a live track that keeps its candidate is never handed to a newcomer, so the user's spot
// appearing elsewhere is not followed at all.
TEST(SpotPipeline, ASteadyLightIsDroppedAndNoLongerHoldsTheTrackAgainstTheSpot) {
  auto run = [](const SteadyLightParams& steady, int until_frame) {
    auto detector = std::make_unique<ScriptedDetector>();
    ScriptedDetector* script = detector.get();
    SpotPipelineParams params;
    params.steady = steady;
    SpotPipeline pipeline(std::move(detector), Eigen::Isometry3d::Identity(), params);
    SpotObservation o;
    for (int k = 0; k <= until_frame; ++k) {
      drivers::ColorImage img = uniformImage(640, 480, 90, 90, 90);
      addGaussian(img, 100.0, 100.0, 0.9, 60, 60, 500);  // the LED
      script->next = {{{100.0, 100.0}, 0.9, 1.5}};
      const double x = 400.0 + 0.8 * std::sin(1.7 * k);  // the user's spot, trembling
      if (k >= 30) {
        drawLaserSpot(img, x, 300.0);
        script->next.push_back({{std::round(x), 300.0}, 0.8, 3.0});
      }
      addNoise(img, 2, 40 + k);
      o = pipeline.process(streamFrame(std::move(img), k));
    }
    return o;
  };
  // Before half a second the light is reported: it is followed like anything else.
  const SpotObservation early = run({}, 10);
  ASSERT_TRUE(early.present);
  EXPECT_NEAR(early.pixel.x(), 100.0, 1.0);
  // Steady for half a second (from frame 16): dropped, nothing is reported.
  EXPECT_FALSE(run({}, 25).present);
  // The spot that appears at frame 30 is followed.
  const SpotObservation later = run({}, 45);
  ASSERT_TRUE(later.present);
  EXPECT_NEAR(later.pixel.x(), 400.0, 1.5);
  // Without the filter the light keeps the track, and the spot is never reported.
  const SpotObservation unfiltered = run(SteadyLightParams{.steady_for_s = 0.0}, 45);
  ASSERT_TRUE(unfiltered.present);
  EXPECT_NEAR(unfiltered.pixel.x(), 100.0, 1.0);
}

// A steady LED is followed until the filter knows it (half a second), and then, after a
// noise excursion makes it live again, for another half second. Joined by a dwell's dropout
// tolerance the two would hold a 1 s button dwell with nobody pointing; each drop of the
// track's light is a retraction, which ends the dwell.
TEST(SpotPipeline, ATrackThatTurnsOutToBeASteadyLightIsRetracted) {
  auto detector = std::make_unique<ScriptedDetector>();
  ScriptedDetector* script = detector.get();
  SpotPipeline pipeline(std::move(detector), Eigen::Isometry3d::Identity());
  const DwellParams button{.dwell_time_s = 1.0, .max_dropout_s = 0.3};
  DwellTracker dwell(button);
  DwellTracker blind(button);  // the same observations with the count wiped
  bool stable = false;
  bool blind_stable = false;
  std::vector<std::uint32_t> count;
  std::vector<bool> present;
  for (int k = 0; k < 60; ++k) {
    // At frame 22 the light's centre shifts by half a pixel (more than steady_px): live again.
    const double x = k < 22 ? 100.0 : 100.5;
    drivers::ColorImage img = uniformImage(640, 480, 90, 90, 90);
    addGaussian(img, x, 100.0, 0.9, 60, 60, 500);
    script->next = {{{x, 100.0}, 0.9, 1.5}};
    addNoise(img, 2, 70 + k);
    const SpotObservation o = pipeline.process(streamFrame(std::move(img), k));
    count.push_back(o.retractions);
    present.push_back(o.present);
    stable = dwell.update(o, o.stamp).stable || stable;
    SpotObservation wiped = o;
    wiped.retractions = 0;
    blind_stable = blind.update(wiped, o.stamp).stable || blind_stable;
  }
  // Reported from its confirmation to the drop, then again once live and confirmed.
  EXPECT_TRUE(present[1]);
  EXPECT_TRUE(present[15]);
  EXPECT_FALSE(present[16]);
  EXPECT_TRUE(present[23]);
  EXPECT_TRUE(present[37]);
  EXPECT_FALSE(present[38]);
  // One retraction at each drop, carried by every observation after it.
  EXPECT_EQ(count[15], 0u);
  EXPECT_EQ(count[16], 1u);
  EXPECT_EQ(count[37], 1u);
  EXPECT_EQ(count[38], 2u);
  EXPECT_EQ(count[59], 2u);
  EXPECT_FALSE(stable);
  EXPECT_TRUE(blind_stable);  // what a dwell without the retraction would have done
  // A reset of the pipeline does not take the count back.
  pipeline.reset();
  EXPECT_EQ(pipeline.latest(milliseconds(2000)).retractions, 2u);
}

// LEDs that blink or pulse (a charger, a router, a device on standby) that the detector
// accepts whenever they are lit: none of them holds a dwell, neither a button's (1 s) nor the
// environment's (3 s), whatever the pattern. `level(k)` is the LED's brightness in frame k
// (30 Hz), 0 for off; the detector reports it in every frame where it is lit.
struct LightRun {
  bool stable_1s = false;
  bool stable_3s = false;
  int reported = 0;
};
template <typename Level>
LightRun runChangingLight(Level level, int frames, const SpotPipelineParams& params = {}) {
  auto detector = std::make_unique<ScriptedDetector>();
  ScriptedDetector* script = detector.get();
  SpotPipeline pipeline(std::move(detector), Eigen::Isometry3d::Identity(), params);
  DwellTracker button(DwellParams{.dwell_time_s = 1.0});
  DwellTracker environment(DwellParams{.dwell_time_s = 3.0});
  LightRun run;
  for (int k = 0; k < frames; ++k) {
    drivers::ColorImage img = uniformImage(640, 480, 60, 70, 80);
    // Noise of +-3 levels around the light (the filter looks nowhere else).
    std::mt19937 noise(900 + k);
    std::uniform_int_distribution<int> d(-3, 3);
    for (int y = 120; y < 280; ++y) {
      for (int x = 240; x < 400; ++x) {
        for (int ch = 0; ch < 3; ++ch) {
          auto& v = img.bgr[(static_cast<std::size_t>(y) * 640 + x) * 3 + ch];
          v = static_cast<std::uint8_t>(v + d(noise));
        }
      }
    }
    const double a = level(k);
    script->next.clear();
    if (a > 0.0) {
      addGaussian(img, 320.3, 200.6, 1.2, 40 * a, 40 * a, 400 * a);
      script->next = {{{320.3, 200.6}, 0.9, 1.5}};
    }
    const SpotObservation o = pipeline.process(streamFrame(std::move(img), k));
    run.reported += o.present ? 1 : 0;
    run.stable_1s = button.update(o, o.stamp).stable || run.stable_1s;
    run.stable_3s = environment.update(o, o.stamp).stable || run.stable_3s;
  }
  return run;
}

TEST(SpotPipeline, LightsThatBlinkOrPulseHoldNoDwell) {
  // Blinking: on for `on` frames of every `period`.
  for (const auto& [on, period] : std::vector<std::pair<int, int>>{
           {12, 24}, {6, 12}, {20, 60}, {14, 45}, {27, 36}, {40, 90}, {9, 90}}) {
    const LightRun r = runChangingLight([&](int k) { return k % period < on ? 1.0 : 0.0; }, 300);
    EXPECT_FALSE(r.stable_1s) << "blink " << on << " of " << period;
    EXPECT_FALSE(r.stable_3s) << "blink " << on << " of " << period;
  }
  // Pulsing: a raised cosine between `floor` and full over `period` frames, down to where it is
  // too faint for a centroid (and below the detector's reach when the floor is 0).
  const auto pulse = [](double floor, int period) {
    return [=](int k) {
      const double a = floor + (1.0 - floor) * 0.5 * (1.0 - std::cos(2.0 * M_PI * k / period));
      return a < 0.02 ? 0.0 : a;
    };
  };
  for (const auto& [floor, period] : std::vector<std::pair<double, int>>{
           {0.0, 45}, {0.0, 90}, {0.05, 150}, {0.2, 60}, {0.3, 120}}) {
    const LightRun r = runChangingLight(pulse(floor, period), 300);
    EXPECT_FALSE(r.stable_1s) << "pulse " << floor << " over " << period;
    EXPECT_FALSE(r.stable_3s) << "pulse " << floor << " over " << period;
  }
  // What the brightness rule is for: by its centre alone, a pulsing light is live while its
  // level changes (the centroid moves by a few tenths of a pixel), long enough for a button.
  SpotPipelineParams centre_only;
  centre_only.steady.level_rule_ratio = 0.0;
  EXPECT_TRUE(runChangingLight(pulse(0.0, 90), 300, centre_only).stable_1s);
}

// The user's spot can rest still enough for the steady-light filter (a head on a rest), but
// a pointer comes to where it rests, and a light is there from the start. The same picture
// from frame 10 on, once reached by a sweep and once lit there from frame 0: only the light
// is retracted, at both of its drops, and the spot found again after a drop stays the user's.
TEST(SpotPipeline, TheUsersSpotAtRestIsNeverRetractedALightThereIs) {
  const auto run = [](bool sweep) {
    auto detector = std::make_unique<ScriptedDetector>();
    ScriptedDetector* script = detector.get();
    SpotPipeline pipeline(std::move(detector), Eigen::Isometry3d::Identity());
    std::vector<SpotObservation> out;
    for (int k = 0; k < 70; ++k) {
      // Swept in 10 px a frame, at rest from frame 10; at frame 40 a half-pixel excursion
      // makes it live again for the filter.
      const double x = sweep && k < 10 ? 300.0 + 10.0 * k : k < 40 ? 400.0 : 400.5;
      drivers::ColorImage img = uniformImage(640, 480, 90, 90, 90);
      addGaussian(img, x, 200.0, 1.0, 60, 60, 500);
      script->next = {{{x, 200.0}, 0.9, 2.0}};
      addNoise(img, 2, 300 + k);
      out.push_back(pipeline.process(streamFrame(std::move(img), k)));
    }
    return out;
  };
  const std::vector<SpotObservation> spot = run(true);
  const std::vector<SpotObservation> light = run(false);
  // Both are dropped by the filter after half a second at rest (from frame 25 and frame 15),
  // live again from frame 40 (reported once confirmed) and dropped again from frame 55.
  EXPECT_TRUE(spot[20].present);
  EXPECT_FALSE(spot[30].present);
  EXPECT_TRUE(light[10].present);
  EXPECT_FALSE(light[20].present);
  for (const auto* o : {&spot, &light}) {
    EXPECT_TRUE((*o)[45].present);
    EXPECT_FALSE((*o)[60].present);
  }
  EXPECT_EQ(spot.back().retractions, 0u);
  EXPECT_EQ(light[20].retractions, 1u);
  EXPECT_EQ(light.back().retractions, 2u);
}

// A light dropped beside the user's spot is not the track: no retraction, and the user's
// dwell completes.
TEST(SpotPipeline, ALightDroppedBesideTheFollowedSpotIsNoRetraction) {
  auto detector = std::make_unique<ScriptedDetector>();
  ScriptedDetector* script = detector.get();
  SpotPipeline pipeline(std::move(detector), Eigen::Isometry3d::Identity());
  DwellTracker dwell(DwellParams{.dwell_time_s = 1.0});
  bool stable = false;
  std::size_t dropped = 0;
  for (int k = 0; k < 45; ++k) {
    drivers::ColorImage img = uniformImage(640, 480, 90, 90, 90);
    const double x = 400.0 + 0.8 * std::sin(1.7 * k);  // the user's spot, trembling
    drawLaserSpot(img, x, 300.0);
    script->next = {{{std::round(x), 300.0}, 0.8, 3.0}};
    if (k >= 5) {  // an LED comes on beside it
      addGaussian(img, 100.0, 100.0, 0.9, 60, 60, 500);
      script->next.push_back({{100.0, 100.0}, 0.9, 1.5});
    }
    addNoise(img, 2, 140 + k);
    const SpotObservation o = pipeline.process(streamFrame(std::move(img), k));
    EXPECT_EQ(pipeline.candidates().size(), k < 5 ? 1u : k < 21 ? 2u : 1u) << "frame " << k;
    dropped += pipeline.candidates().size() < script->next.size() ? 1 : 0;
    if (k == 0) continue;  // the spot is reported once confirmed
    ASSERT_TRUE(o.present) << "frame " << k;
    EXPECT_NEAR(o.pixel.x(), 400.0, 1.5) << "frame " << k;
    EXPECT_EQ(o.retractions, 0u) << "frame " << k;
    stable = dwell.update(o, o.stamp).stable || stable;
  }
  EXPECT_EQ(dropped, 24u);  // the LED, steady from frame 21 on
  EXPECT_TRUE(stable);
}

// A beam split by an object's outline, seen by a camera 1 m above the table looking straight
// down: part A on a box 0.4 m tall (depth 0.6 m), the rest B past its edge on the table (depth
// 1 m). The track is on whichever part came first; the part that stands higher takes it.
TEST(SpotPipeline, OfABeamSplitInTwoThePartThatStandsHigherIsFollowed) {
  Eigen::Isometry3d X_BaseCamera = Eigen::Isometry3d::Identity();
  X_BaseCamera.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
  X_BaseCamera.translation() = Eigen::Vector3d(0.0, 0.0, 1.0);
  const Eigen::Vector2d a(200.0, 240.0), b(280.0, 240.0);  // 80 px apart
  // first: the part the track starts on (alone for frames 0-4); both from frame 5.
  // R_BaseTable: how base_link is turned against the table's frame (z up), and `up` the
  // pipeline's up in base_link.
  const auto run = [&](const Eigen::Vector2d& first, double split_rise_m, double box_mm,
                       const Eigen::Vector3d& up = Eigen::Vector3d::UnitZ(),
                       const Eigen::Matrix3d& R_BaseTable = Eigen::Matrix3d::Identity()) {
    auto detector = std::make_unique<ScriptedDetector>();
    ScriptedDetector* script = detector.get();
    SpotPipelineParams params;
    params.steady.steady_for_s = 0.0;  // the scripted candidates stand on a blank image
    params.split_rise_m = split_rise_m;
    params.up = up;
    Eigen::Isometry3d X_BaseTable = Eigen::Isometry3d::Identity();
    X_BaseTable.linear() = R_BaseTable;
    SpotPipeline pipeline(std::move(detector), X_BaseTable * X_BaseCamera, params);
    std::vector<SpotObservation> out;
    for (int k = 0; k < 12; ++k) {
      const Eigen::Vector2d tremor(0.3 * (k % 3), 0.0);
      script->next = {{first + tremor, 0.9, 3.0}};
      if (k >= 5) script->next.push_back({(first == a ? b : a) + tremor, 0.95, 3.0});
      drivers::RgbdFrame f;
      f.color = uniformImage(640, 480, 110, 110, 110);
      f.depth = {640, 480, std::vector<std::uint16_t>(640 * 480, 1000)};
      for (int v = 200; v < 280; ++v) {
        for (int u = 160; u < 240; ++u) f.depth.mm[static_cast<std::size_t>(v) * 640 + u] = box_mm;
      }
      f.stamp = milliseconds(33 * k);
      f.sequence = k + 1;
      out.push_back(pipeline.process(f));
    }
    return out;
  };
  // The track arrives on the table part B; from frame 6 (A seen in two frames) it is on A,
  // placed on the box at once, not smoothed over from the table.
  const std::vector<SpotObservation> from_table = run(b, 0.02, 600);
  for (int k = 1; k < 12; ++k) {
    const SpotObservation& o = from_table[static_cast<std::size_t>(k)];
    ASSERT_TRUE(o.present) << "frame " << k;
    EXPECT_NEAR(o.pixel.x(), (k >= 6 ? a.x() : b.x()) + 0.3 * (k % 3), 1e-9) << "frame " << k;
    EXPECT_NEAR(o.point.z(), k >= 6 ? 0.4 : 0.0, 0.002) << "frame " << k;
  }
  // A track on the box part stays there when the lower part appears.
  for (const SpotObservation& o : run(a, 0.02, 600)) {
    if (o.present) {
      EXPECT_NEAR(o.point.z(), 0.4, 0.002);
    }
  }
  // Off, or with the box only 1 cm tall (both parts on about one surface: not told apart),
  // the track stays on the part it came to.
  for (const SpotObservation& o : run(b, 0.0, 600)) {
    if (o.present) {
      EXPECT_NEAR(o.pixel.x(), 280.0, 1.0);
    }
  }
  for (const SpotObservation& o : run(b, 0.02, 990)) {
    if (o.present) {
      EXPECT_NEAR(o.pixel.x(), 280.0, 1.0);
    }
  }
  EXPECT_FALSE(from_table[0].present);  // a new track waits for its second frame
  // An arm on a wall: its base_link -x points up (table z), its z along the table's x. Told
  // so (up = -x, of any length), the box part is followed as before; told nothing, "higher"
  // is along the table's x, where the table part lies (0.05 m farther), and the track goes
  // the wrong way.
  const Eigen::Matrix3d R_wall =
      Eigen::AngleAxisd(-M_PI / 2, Eigen::Vector3d::UnitY()).toRotationMatrix();
  ASSERT_TRUE((R_wall * Eigen::Vector3d::UnitZ()).isApprox(-Eigen::Vector3d::UnitX()));
  const std::vector<SpotObservation> wall = run(b, 0.02, 600, {-2.0, 0.0, 0.0}, R_wall);
  EXPECT_NEAR(wall[11].pixel.x(), a.x() + 0.3 * (11 % 3), 1e-9);
  EXPECT_NEAR(wall[11].point.x(), -0.4, 0.002);
  const std::vector<SpotObservation> untold = run(a, 0.02, 600, Eigen::Vector3d::UnitZ(), R_wall);
  EXPECT_NEAR(untold[11].pixel.x(), b.x() + 0.3 * (11 % 3), 1e-9);
  // And upside down on a table (up = -z) the table part wins.
  EXPECT_NEAR(run(a, 0.02, 600, -Eigen::Vector3d::UnitZ())[11].pixel.x(), b.x() + 0.3 * (11 % 3),
              1e-9);
}

// The same for a low object: part A on a box 5 cm tall, part B past its edge on the table,
// 30 px apart, inside the gate's 40 px. The gate continues with the more confident part, B;
// the pipeline follows A once both have been seen in two frames.
TEST(SpotPipeline, OfASplitInsideTheGateThePartThatStandsHigherIsFollowed) {
  Eigen::Isometry3d X_BaseCamera = Eigen::Isometry3d::Identity();
  X_BaseCamera.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
  X_BaseCamera.translation() = Eigen::Vector3d(0.0, 0.0, 1.0);
  const Eigen::Vector2d a(200.0, 240.0), b(230.0, 240.0);
  // a_from: the first frame with part A (B alone before); a_only_at: one frame with A alone.
  const auto run = [&](int a_from, int a_until, double box_mm, double split_rise_m = 0.02) {
    auto detector = std::make_unique<ScriptedDetector>();
    ScriptedDetector* script = detector.get();
    SpotPipelineParams params;
    params.steady.steady_for_s = 0.0;
    params.split_rise_m = split_rise_m;
    SpotPipeline pipeline(std::move(detector), X_BaseCamera, params);
    std::vector<SpotObservation> out;
    for (int k = 0; k < 14; ++k) {
      const Eigen::Vector2d tremor(0.3 * (k % 3), 0.0);
      script->next = {{b + tremor, 0.97, 3.0}};
      if (k >= a_from && k < a_until) script->next.push_back({a + tremor, 0.9, 3.0});
      drivers::ColorImage img = uniformImage(640, 480, 110, 110, 110);
      drivers::RgbdFrame f = streamFrame(std::move(img), k);
      for (int v = 200; v < 280; ++v) {
        for (int u = 160; u < 215; ++u) f.depth.mm[static_cast<std::size_t>(v) * 640 + u] = box_mm;
      }
      out.push_back(pipeline.process(f));
    }
    return out;
  };
  const std::vector<SpotObservation> split = run(5, 14, 950);
  for (int k = 1; k < 14; ++k) {
    const SpotObservation& o = split[static_cast<std::size_t>(k)];
    ASSERT_TRUE(o.present) << "frame " << k;
    EXPECT_NEAR(o.pixel.x(), (k >= 6 ? a.x() : b.x()) + 0.3 * (k % 3), 1e-9) << "frame " << k;
    // On the box at once from frame 6: the smoothing starts there, no glide from the table.
    EXPECT_NEAR(o.point.z(), k >= 6 ? 0.05 : 0.0, 0.003) << "frame " << k;
  }
  // Part A in one frame only (a glint on the box, say): not followed.
  for (const SpotObservation& o : run(7, 8, 950)) {
    if (o.present) {
      EXPECT_NEAR(o.pixel.x(), b.x(), 1.0);
    }
  }
  // Both parts on one surface (no box), or the rule off: the gate's choice stays.
  for (const SpotObservation& o : run(5, 14, 1000)) {
    if (o.present) {
      EXPECT_NEAR(o.pixel.x(), b.x(), 1.0);
    }
  }
  for (const SpotObservation& o : run(5, 14, 950, 0.0)) {
    if (o.present) {
      EXPECT_NEAR(o.pixel.x(), b.x(), 1.0);
    }
  }
  // When part A goes (frame 10 on), the track is on B again, the same track throughout.
  const std::vector<SpotObservation> ends = run(5, 10, 950);
  EXPECT_NEAR(ends[9].pixel.x(), a.x(), 1.0);
  EXPECT_NEAR(ends[11].pixel.x(), b.x() + 0.3 * (11 % 3), 1e-9);
  EXPECT_NEAR(ends[11].point.z(), 0.0, 0.003);
}

TEST(SpotPipeline, RenderedSpotAtAKnownPointComesBackWithinFiveMillimetres) {
  using namespace laserbt::drivers::sim;
  ReferenceSceneOptions options;
  options.objects = false;
  const Scene scene = makeReferenceScene(options);
  CameraRenderer renderer{CameraParams{}};
  const Eigen::Isometry3d X_BaseCamera = renderer.params().X_BaseCamera;
  std::mt19937_64 rng(2024);
  const Eigen::Vector3d targets[] = {
      {0.45, 0.0, 0.0}, {0.25, -0.25, 0.0}, {0.7, 0.3, 0.0}, {0.2, 0.3, 0.0}};
  for (const Eigen::Vector3d& target : targets) {
    SpotPipeline pipeline(makeClassicalDetector(), X_BaseCamera);
    LaserSpot spot;
    spot.point = target;
    spot.normal = Eigen::Vector3d::UnitZ();
    SpotObservation o;
    for (int k = 0; k < 4; ++k) {
      RenderedFrame f = renderer.render(scene, spot, rng);
      ASSERT_TRUE(f.spot.visible);
      f.frame.stamp = milliseconds(33 * k);
      f.frame.sequence = k + 1;
      o = pipeline.process(f.frame);
    }
    ASSERT_TRUE(o.present) << "target " << target.transpose() << " status "
                           << static_cast<int>(o.status);
    EXPECT_LT((o.point - target).norm(), 0.005)
        << "target " << target.transpose() << " got " << o.point.transpose();
  }
}

}  // namespace
}  // namespace laserbt::perception
