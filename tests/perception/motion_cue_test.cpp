#include "perception/motion_cue.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "synthetic_images.h"
#include "tests/error_message.h"

namespace laserbt::perception {
namespace {

using namespace laserbt::perception::testing;
using laserbt::test_support::errorOf;

// A printed page in office light: near-white paper with dark strokes and red dots, the kind of
// texture among which a faint spot is lost in a single image.
drivers::ColorImage printedPage() {
  drivers::ColorImage img = uniformImage(320, 240, 200, 205, 210);
  for (int k = 0; k < 12; ++k) fillRect(img, 10 + 25 * k, 20, 12 + 25 * k, 220, 40, 40, 40);
  for (int k = 0; k < 9; ++k) fillRect(img, 0, 15 + 25 * k, 319, 16 + 25 * k, 60, 60, 60);
  for (int k = 0; k < 40; ++k) {
    const int x = 7 + 31 * (k % 10), y = 11 + 57 * (k / 10);
    fillRect(img, x, y, x + 1, y + 1, 40, 40, 220);
  }
  return img;
}

// The page with fresh sensor noise, and a faint red spot (R + `rise` at its centre) when rise > 0.
drivers::ColorImage frame(const drivers::ColorImage& page, std::uint32_t seed, double x = 0.0,
                          double y = 0.0, double rise = 0.0) {
  drivers::ColorImage img = page;
  if (rise > 0.0) addGaussian(img, x, y, 1.5, 0.15 * rise, 0.15 * rise, rise);
  addNoise(img, 3, seed);
  return img;
}

TEST(MotionCue, AStillSceneWithNoiseGivesNoPeak) {
  MotionCue cue;
  const drivers::ColorImage page = printedPage();
  std::vector<MotionPeak> peaks;
  for (std::uint32_t i = 0; i < 90; ++i) {
    cue.observe(frame(page, i), peaks);
    EXPECT_TRUE(peaks.empty()) << "frame " << i << ": peak at (" << peaks[0].pixel.x() << ", "
                               << peaks[0].pixel.y() << ") snr " << peaks[0].snr;
  }
  EXPECT_EQ(cue.restarts(), 1u);
  EXPECT_EQ(cue.framesSinceRestart(), 90);
}

// 25 levels of red on near-white print, moving with a tremor of a pixel: found in every frame
// within a pixel and a half, also while it rests for 3 s (90 frames: a dwell).
TEST(MotionCue, AFaintSpotIsFoundWhereItAppearsAndWhileItRests) {
  MotionCue cue;
  const drivers::ColorImage page = printedPage();
  std::vector<MotionPeak> peaks;
  for (std::uint32_t i = 0; i < 10; ++i) cue.observe(frame(page, i), peaks);
  int found = 0;
  for (std::uint32_t i = 10; i < 100; ++i) {
    const double x = 150.3 + 0.8 * std::sin(0.9 * i), y = 101.6 + 0.8 * std::cos(1.3 * i);
    cue.observe(frame(page, i, x, y, 25.0), peaks);
    ASSERT_FALSE(peaks.empty()) << "frame " << i;
    const MotionPeak& p = peaks.front();
    EXPECT_LT(std::hypot(p.pixel.x() - x, p.pixel.y() - y), 1.5) << "frame " << i;
    EXPECT_GT(p.snr, cue.params().min_snr);
    EXPECT_GT(p.red_rise, p.rest_rise);
    found += 1;
  }
  EXPECT_EQ(found, 90);
}

// Light that goes away is no peak, and is forgotten within a second: a spot there when the
// stream starts leaves, and is found when it comes back 40 frames later.
TEST(MotionCue, LightThatLeavesIsNoPeakAndIsSoonForgotten) {
  MotionCue cue;
  const drivers::ColorImage page = printedPage();
  std::vector<MotionPeak> peaks;
  for (std::uint32_t i = 0; i < 5; ++i) cue.observe(frame(page, i, 80.0, 60.0, 60.0), peaks);
  for (std::uint32_t i = 5; i < 45; ++i) {
    cue.observe(frame(page, i), peaks);
    EXPECT_TRUE(peaks.empty()) << "frame " << i;
  }
  cue.observe(frame(page, 45, 80.0, 60.0, 40.0), peaks);
  ASSERT_FALSE(peaks.empty());
  EXPECT_LT(std::hypot(peaks.front().pixel.x() - 80.0, peaks.front().pixel.y() - 60.0), 1.5);
}

// A grey block sliding over the page (an arm, a hand) and a white glint appearing are changes,
// but no red pointer's light: no peak.
TEST(MotionCue, AMovingBlockAndAWhiteGlintAreNotPointerLight) {
  MotionCue cue;
  const drivers::ColorImage page = printedPage();
  std::vector<MotionPeak> peaks;
  for (std::uint32_t i = 0; i < 10; ++i) cue.observe(frame(page, i), peaks);
  for (std::uint32_t i = 10; i < 40; ++i) {
    drivers::ColorImage img = page;
    const int x0 = 40 + 4 * static_cast<int>(i);
    fillRect(img, x0, 100, x0 + 30, 130, 90, 90, 95);
    addGaussian(img, 250.0, 180.0, 1.5, 60.0, 60.0, 60.0);
    addNoise(img, 3, i);
    cue.observe(img, peaks);
    for (const MotionPeak& p : peaks) {
      ADD_FAILURE() << "frame " << i << ": peak at (" << p.pixel.x() << ", " << p.pixel.y()
                    << ") red " << p.red_rise << " rest " << p.rest_rise << " darkening "
                    << p.darkening;
    }
  }
}

// A new scene (the camera turned to another table) restarts the background instead of making every
// edge a peak; nothing is reported in the first warmup_frames frames (3), the one it restarted
// on included.
TEST(MotionCue, ANewSceneRestartsTheBackground) {
  MotionCue cue;
  const drivers::ColorImage page = printedPage();
  drivers::ColorImage other = uniformImage(320, 240, 60, 60, 60);
  std::vector<MotionPeak> peaks;
  for (std::uint32_t i = 0; i < 10; ++i) cue.observe(frame(page, i), peaks);
  EXPECT_EQ(cue.restarts(), 1u);
  cue.observe(frame(other, 10), peaks);
  EXPECT_TRUE(peaks.empty());
  EXPECT_EQ(cue.restarts(), 2u);
  EXPECT_EQ(cue.framesSinceRestart(), 1);
  for (std::uint32_t i = 11; i < 13; ++i) {
    cue.observe(frame(other, i, 100.0, 100.0, 80.0), peaks);
    EXPECT_TRUE(peaks.empty()) << "warming up, frame " << i;
  }
  cue.observe(frame(other, 13, 100.0, 100.0, 80.0), peaks);
  EXPECT_FALSE(peaks.empty());
  cue.reset();
  cue.observe(frame(other, 15), peaks);
  EXPECT_EQ(cue.restarts(), 3u);
  EXPECT_EQ(cue.framesSinceRestart(), 1);
}

TEST(MotionCue, MalformedOrTinyImagesRestartAndGiveNoPeak) {
  MotionCue cue;
  std::vector<MotionPeak> peaks{MotionPeak{}};
  drivers::ColorImage bad;
  bad.width = 64;
  bad.height = 64;
  bad.bgr.resize(10);
  cue.observe(bad, peaks);
  EXPECT_TRUE(peaks.empty());
  EXPECT_EQ(cue.framesSinceRestart(), 0);
  cue.observe(uniformImage(16, 16, 0, 0, 0), peaks);
  EXPECT_TRUE(peaks.empty());
  EXPECT_EQ(cue.framesSinceRestart(), 0);
}

TEST(MotionCue, InvalidParametersAreNamed) {
  EXPECT_EQ(errorOf([] { MotionCue({.learn_rate = 0.0}); }),
            "motion cue: learn_rate must be in (0, 1], got 0");
  EXPECT_EQ(errorOf([] { MotionCue({.hold_rate = 0.2}); }),
            "motion cue: hold_rate must be in [0, learn_rate], got 0.2");
  EXPECT_EQ(errorOf([] { MotionCue({.min_snr = -1.0}); }),
            "motion cue: min_snr must be > 0, got -1");
  EXPECT_EQ(errorOf([] { MotionCue({.max_peaks = -1}); }),
            "motion cue: max_peaks must be >= 0, got -1");
  EXPECT_EQ(errorOf([] { MotionCue({.warmup_frames = 0}); }),
            "motion cue: warmup_frames must be >= 1, got 0");
  EXPECT_EQ(errorOf([] { MotionCue({.scene_change_share = 1.5}); }),
            "motion cue: scene_change_share must be in (0, 1], got 1.5");
}

}  // namespace
}  // namespace laserbt::perception
