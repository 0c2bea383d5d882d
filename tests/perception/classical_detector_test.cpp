#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "drivers/sim/camera_renderer.h"
#include "drivers/sim/dataset.h"
#include "drivers/sim/reference_scene.h"
#include "perception/detector_features.h"
#include "perception/spot_detector.h"
#include "synthetic_images.h"
#include "tests/error_message.h"

namespace laserbt::perception {
namespace {

using namespace laserbt::perception::testing;
using laserbt::test_support::errorOf;

double bestConfidence(SpotDetector& d, const drivers::ColorImage& img) {
  std::vector<SpotCandidate> c;
  EXPECT_EQ(d.detect(img, c), DetectStatus::kOk);
  return c.empty() ? 0.0 : c.front().confidence;
}

// Drawn spots (saturated Gaussian core in a red halo) on plain grey, black, orange and olive.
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
  const auto errorWith = [](const auto& change) {
    ClassicalDetectorParams p;
    change(p);
    return errorOf([&] { makeClassicalDetector(p); });
  };
  EXPECT_EQ(errorWith([](auto& p) { p.background_window_px = 4; }),
            "ClassicalDetector: background_window_px must be odd and >= 3, got 4");
  EXPECT_EQ(errorWith([](auto& p) { p.max_seeds = 0; }),
            "ClassicalDetector: max_seeds must be >= 1, got 0");
  EXPECT_EQ(errorWith([](auto& p) { p.max_radius_px = 2000.0; }),
            "ClassicalDetector: need 0 < min_radius_px < max_radius_px <= 1000, got "
            "0.800000 and 2000.000000");
  EXPECT_EQ(errorWith([](auto& p) {
              p.model = {ScoreTree{}};
              p.model[0].above_feature = 23;
            }),
            "ClassicalDetector: model tree uses feature 23, features are 0..22");
}

// The confidence is sigmoid(bias + the leaf each depth-2 tree reaches): a one-tree model that
// splits on the seed map (feature 16), then on the contrast (feature 1, contrast / 100), gives
// each kind of blob its own leaf.
TEST(ClassicalDetector, DepthTwoTreesScoreTheLeafTheFeaturesReach) {
  ClassicalDetectorParams p;
  p.min_confidence = 0.0;
  p.max_candidates = 100;
  p.model_bias = 0.25;
  ScoreTree tree;
  tree.feature = 16;  // chroma seed: 0 or 1
  tree.threshold = 0.5;
  tree.below_feature = 1;
  tree.below_threshold = 0.5;  // contrast 50 levels
  tree.above_feature = 1;
  tree.above_threshold = 100.0;  // never reached
  tree.leaf = {-1.0, 2.0, 0.5, -3.0};
  p.model = {tree};
  auto d = makeClassicalDetector(p);
  auto img = uniformImage(640, 480, 60, 60, 60);
  addNoise(img, 2, 3);
  drawLaserSpot(img, 300.0, 200.0);
  std::vector<SpotCandidate> c;
  ASSERT_EQ(d->detect(img, c), DetectStatus::kOk);
  std::vector<SpotFeatures> features;
  ASSERT_TRUE(lastClassicalFeatures(*d, features));
  ASSERT_FALSE(features.empty());
  auto sigmoid = [](double z) { return 1.0 / (1.0 + std::exp(-z)); };
  bool saw_bright = false, saw_chroma = false;
  for (const SpotFeatures& f : features) {
    if (f.radius_px < p.min_radius_px || f.radius_px > p.max_radius_px) continue;
    const double leaf = f.chroma_seed ? 0.5 : (f.contrast >= 50.0 ? 2.0 : -1.0);
    EXPECT_NEAR(f.confidence, sigmoid(0.25 + leaf), 1e-12) << f.contrast << " " << f.chroma_seed;
    if (!f.chroma_seed && f.contrast >= 50.0) saw_bright = true;
    if (f.chroma_seed) saw_chroma = true;
  }
  EXPECT_TRUE(saw_bright);
  EXPECT_TRUE(saw_chroma);
}

// A motion-blurred spot: a streak whose brightness falls along its length (the beam moved
// during the exposure). The half-maximum blob is only the bright end; the streak re-grown at
// a low share of the contrast gives its centre, which is where the label (the beam at
// mid-exposure) is.
TEST(ClassicalDetector, MotionBlurStreakIsMeasuredAtItsCentre) {
  for (const double angle : {0.0, 0.6, 2.0}) {
    auto img = uniformImage(640, 480, 70, 80, 90);
    addNoise(img, 2, 17);
    const double cx = 320.4, cy = 240.6, length = 22.0;
    const int steps = 23;
    for (int i = 0; i < steps; ++i) {
      const double t = static_cast<double>(i) / (steps - 1) - 0.5;
      const double gain = 1.0 - 0.6 * (t + 0.5);  // bright at one end, 40 % at the other
      const double x = cx + t * length * std::cos(angle), y = cy + t * length * std::sin(angle);
      addGaussian(img, x, y, 1.2, 8 * gain, 8 * gain, 30 * gain);
    }
    ClassicalDetectorParams p;
    p.min_confidence = 0.0;
    auto d = makeClassicalDetector(p);
    std::vector<SpotCandidate> c;
    ASSERT_EQ(d->detect(img, c), DetectStatus::kOk);
    std::vector<SpotFeatures> features;
    ASSERT_TRUE(lastClassicalFeatures(*d, features));
    const SpotFeatures* streak = nullptr;
    for (const SpotFeatures& f : features) {
      if (f.streak_growth > 0.0 && !f.chroma_seed) {
        streak = &f;
        break;
      }
    }
    ASSERT_NE(streak, nullptr) << "angle " << angle;
    EXPECT_NEAR(streak->pixel.x(), cx, 2.0) << "angle " << angle;
    EXPECT_NEAR(streak->pixel.y(), cy, 2.0) << "angle " << angle;
    EXPECT_NEAR(streak->length_px, length, 0.3 * length) << "angle " << angle;
    EXPECT_GT(streak->elongation, 2.5) << "angle " << angle;
  }
}

// Regression: at the default laser power a spot on the white paper keyboard (the z_plus
// button centre of trees/keyboards/paper_keyboard.xml, about 1.6 m from the camera) saturates
// the core white and the red halo only clips R; the half-maximum blob used to grow over the
// whole paper and the spot got no candidate. A spot on the wooden table must still be found.
TEST(ClassicalDetector, FindsRenderedSpotsOnThePaperKeyboardAndOnTheTable) {
  using namespace laserbt::drivers::sim;
  CameraRenderer renderer{CameraParams{}};
  const Scene scene = makeReferenceScene();
  auto d = makeClassicalDetector();
  for (const Eigen::Vector3d& point :
       {Eigen::Vector3d(0.450, 0.448, 0.0), Eigen::Vector3d(0.45, 0.05, 0.0)}) {
    std::mt19937_64 rng(5);
    LaserSpot spot;
    spot.point = point;
    const RenderedFrame f = renderer.render(scene, spot, rng);
    ASSERT_TRUE(f.spot.visible) << point.transpose();
    std::vector<SpotCandidate> c;
    ASSERT_EQ(d->detect(f.frame.color, c), DetectStatus::kOk);
    ASSERT_FALSE(c.empty()) << point.transpose();
    EXPECT_NEAR(c[0].pixel.x(), f.spot.x, 1.5) << point.transpose();
    EXPECT_NEAR(c[0].pixel.y(), f.spot.y, 1.5) << point.transpose();
    EXPECT_GE(c[0].confidence, 0.55) << point.transpose();
  }
}

// A beam from the user's head towards (0.5, -0.2, 0) is blocked by the reference box at
// (0.55, -0.2): the renderer draws no spot although that table point is in view. Nothing may
// be reported there (no invented spot).
TEST(ClassicalDetector, BlockedBeamGivesNoSpotAtTheAimedPoint) {
  using namespace laserbt::drivers::sim;
  CameraRenderer renderer{CameraParams{}};
  const Scene scene = makeReferenceScene();
  std::mt19937_64 rng(5);
  LaserSpot spot;
  spot.point = Eigen::Vector3d(0.5, -0.2, 0.0);
  const RenderedFrame f = renderer.render(scene, spot, rng);
  auto d = makeClassicalDetector();
  std::vector<SpotCandidate> c;
  ASSERT_EQ(d->detect(f.frame.color, c), DetectStatus::kOk);
  EXPECT_TRUE(c.empty() || c[0].confidence < 0.55) << c[0].pixel.transpose();
}

// Regression: bright light (ambient >= 0.5) was where most spots were missed (held-out hard
// set: 273 of 545). On these 16 bright frames with a spot (fixed seed) the stump model found
// 8, the depth-2 tree model finds 12; nothing may be reported on the frames without a spot
// beyond one.
TEST(ClassicalDetector, FindsMostSpotsOnRenderedBrightFrames) {
  using namespace laserbt::drivers::sim;
  CameraRenderer renderer{CameraParams{}};
  std::mt19937_64 rng(12);
  auto d = makeClassicalDetector();
  std::vector<SpotCandidate> c;
  int with_spot = 0, found = 0, without = 0, false_pos = 0;
  while (with_spot < 16) {
    const SceneConditions cond = sampleConditions(DatasetKind::kHard, 0.2, rng);
    if (cond.ambient < 0.5) continue;  // not rendered: only bright scenes
    const RenderedFrame f = renderConditions(cond, renderer, rng);
    ASSERT_EQ(d->detect(f.frame.color, c), DetectStatus::kOk);
    const bool reported = !c.empty() && c[0].confidence >= 0.55;
    if (!f.spot.visible) {
      ++without;
      false_pos += reported ? 1 : 0;
      continue;
    }
    ++with_spot;
    if (reported && std::hypot(c[0].pixel.x() - f.spot.x, c[0].pixel.y() - f.spot.y) <= 8.0) {
      ++found;
    }
  }
  EXPECT_GE(found, 11) << "of " << with_spot;
  EXPECT_LE(false_pos, 1) << "of " << without;
}

// Rendered hard frames: a small regression set (the >= 2000-frame held-out evaluation is
// `laserbt eval-detector`, see perception/DETECTOR.md). The goals (recall >= 0.99,
// false-positive rate <= 0.005) are not met yet; this pins what the detector does achieve and
// that it beats the HSV baseline on the same frames.
TEST(ClassicalDetector, RenderedHardFramesBeatTheBaseline) {
  using namespace laserbt::drivers::sim;
  CameraRenderer renderer{CameraParams{}};
  std::mt19937_64 rng(424242);
  auto classical = makeClassicalDetector();
  auto baseline = makeHsvBaselineDetector();
  struct Score {
    int correct = 0, false_pos = 0;
  } ours, theirs;
  int with_spot = 0;
  std::vector<SpotCandidate> c;
  auto judge = [](const std::vector<SpotCandidate>& c, const SpotLabel& l, Score& s) {
    const bool reported = !c.empty() && c[0].confidence >= 0.55;
    if (!reported) return;
    if (l.visible && std::hypot(c[0].pixel.x() - l.x, c[0].pixel.y() - l.y) <= 8.0) {
      ++s.correct;
    } else {
      ++s.false_pos;  // reported where there is no spot, or in the wrong place
    }
  };
  for (int i = 0; i < 12; ++i) {
    const SceneConditions cond = sampleConditions(DatasetKind::kHard, 0.2, rng);
    const RenderedFrame f = renderConditions(cond, renderer, rng);
    with_spot += f.spot.visible ? 1 : 0;
    ASSERT_EQ(classical->detect(f.frame.color, c), DetectStatus::kOk);
    judge(c, f.spot, ours);
    ASSERT_EQ(baseline->detect(f.frame.color, c), DetectStatus::kOk);
    judge(c, f.spot, theirs);
  }
  ASSERT_GE(with_spot, 6);
  EXPECT_GE(2 * ours.correct, with_spot) << "recall below 0.5";
  EXPECT_LE(ours.false_pos, 1);
  EXPECT_GT(ours.correct - ours.false_pos, theirs.correct - theirs.false_pos);
}

}  // namespace
}  // namespace laserbt::perception
