#include <gtest/gtest.h>

#include <random>

#include "drivers/sim/camera_renderer.h"
#include "drivers/sim/dataset.h"
#include "perception/spot_detector.h"
#include "synthetic_images.h"

namespace laserbt::perception {
namespace {

using namespace laserbt::perception::testing;

double bestConfidence(SpotDetector& d, const drivers::ColorImage& img) {
  std::vector<SpotCandidate> c;
  EXPECT_EQ(d.detect(img, c), DetectStatus::kOk);
  return c.empty() ? 0.0 : c.front().confidence;
}

TEST(ClassicalDetector, FindsTheSpotOnPlainSurfacesWithSubpixelAccuracy) {
  auto d = makeClassicalDetector();
  struct Bg {
    std::uint8_t b, g, r;
  };
  const Bg backgrounds[] = {{200, 200, 200}, {30, 30, 30}, {60, 110, 170}, {120, 120, 60}};
  for (const Bg& bg : backgrounds) {
    auto img = uniformImage(640, 480, bg.b, bg.g, bg.r);
    addNoise(img, 3, 11);
    drawLaserSpot(img, 250.3, 310.7);
    std::vector<SpotCandidate> c;
    ASSERT_EQ(d->detect(img, c), DetectStatus::kOk);
    ASSERT_FALSE(c.empty()) << "background " << int(bg.r);
    EXPECT_NEAR(c[0].pixel.x(), 250.3, 0.5) << "background " << int(bg.r);
    EXPECT_NEAR(c[0].pixel.y(), 310.7, 0.5) << "background " << int(bg.r);
    EXPECT_GE(c[0].confidence, 0.55) << "background " << int(bg.r);
  }
}

TEST(ClassicalDetector, EmptyImageGivesNoCandidate) {
  auto d = makeClassicalDetector();
  auto img = uniformImage(640, 480, 100, 100, 100);
  addNoise(img, 4, 5);
  std::vector<SpotCandidate> c;
  ASSERT_EQ(d->detect(img, c), DetectStatus::kOk);
  EXPECT_TRUE(c.empty());
}

TEST(ClassicalDetector, RedObjectsAndLedsScoreBelowTheGate) {
  auto d = makeClassicalDetector();
  auto img = uniformImage(640, 480, 150, 150, 150);
  fillRect(img, 100, 100, 160, 150, 20, 20, 220);  // red box
  EXPECT_LT(bestConfidence(*d, img), 0.55);
  auto led = uniformImage(640, 480, 90, 90, 90);
  addGaussian(led, 300, 200, 1.2, 600, 600, 600);  // white LED: no red halo
  EXPECT_LT(bestConfidence(*d, led), 0.55);
  auto red_led = uniformImage(640, 480, 90, 90, 90);
  addGaussian(red_led, 300, 200, 1.5, 0, 0, 600);  // red LED: no white core
  EXPECT_LT(bestConfidence(*d, red_led), 0.55);
}

TEST(ClassicalDetector, PrefersTheSpotOverDistractorsInTheSameImage) {
  auto d = makeClassicalDetector();
  auto img = uniformImage(640, 480, 140, 140, 150);
  fillRect(img, 400, 50, 470, 120, 20, 20, 220);
  addGaussian(img, 100, 400, 1.2, 600, 600, 600);
  drawLaserSpot(img, 520.0, 300.0);
  std::vector<SpotCandidate> c;
  ASSERT_EQ(d->detect(img, c), DetectStatus::kOk);
  ASSERT_FALSE(c.empty());
  EXPECT_NEAR(c[0].pixel.x(), 520.0, 1.0);
  EXPECT_NEAR(c[0].pixel.y(), 300.0, 1.0);
}

TEST(ClassicalDetector, SpotAtTheImageBorderIsFound) {
  auto d = makeClassicalDetector();
  auto img = uniformImage(640, 480, 120, 120, 120);
  drawLaserSpot(img, 3.0, 240.0);
  std::vector<SpotCandidate> c;
  ASSERT_EQ(d->detect(img, c), DetectStatus::kOk);
  ASSERT_FALSE(c.empty());
  EXPECT_NEAR(c[0].pixel.x(), 3.0, 1.5);
}

TEST(ClassicalDetector, RejectsBadParameters) {
  ClassicalDetectorParams p;
  p.background_window_px = 4;
  try {
    makeClassicalDetector(p);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "ClassicalDetector: background_window_px must be odd and >= 3, got 4");
  }
}

// Rendered hard frames (a small set; the full >= 2000-frame evaluation is `laserbt
// eval-detector`, see perception/DETECTOR.md).
TEST(ClassicalDetector, RenderedHardFramesMeetTheGoalsOnASmallSet) {
  using namespace laserbt::drivers::sim;
  CameraRenderer renderer{CameraParams{}};
  std::mt19937_64 rng(424242);
  auto d = makeClassicalDetector();
  int with_spot = 0, correct = 0, without = 0, false_pos = 0;
  std::vector<SpotCandidate> c;
  for (int i = 0; i < 40; ++i) {
    const SceneConditions cond = sampleConditions(DatasetKind::kHard, 0.2, rng);
    const RenderedFrame f = renderConditions(cond, renderer, rng);
    ASSERT_EQ(d->detect(f.frame.color, c), DetectStatus::kOk);
    const bool reported = !c.empty() && c[0].confidence >= 0.55;
    if (f.spot.visible) {
      ++with_spot;
      if (reported && std::hypot(c[0].pixel.x() - f.spot.x, c[0].pixel.y() - f.spot.y) <= 8.0) {
        ++correct;
      }
    } else {
      ++without;
      if (reported) ++false_pos;
    }
  }
  ASSERT_GT(with_spot, 20);
  EXPECT_GE(correct, with_spot - 1) << "of " << with_spot;
  EXPECT_LE(false_pos, 0) << "of " << without;
}

}  // namespace
}  // namespace laserbt::perception
