#include "perception/steady_light_filter.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <random>

#include "drivers/sim/camera_renderer.h"
#include "drivers/sim/reference_scene.h"
#include "drivers/sim/scene.h"
#include "drivers/sim/world/simulated_user.h"
#include "synthetic_images.h"

namespace laserbt::perception {
namespace {

using std::chrono::milliseconds;
using namespace laserbt::perception::testing;

constexpr double kPi = 3.14159265358979323846;

Timestamp frameStamp(int k) { return milliseconds(33 * k); }  // 30 Hz

// A small red LED: a saturated core one or two pixels wide.
drivers::ColorImage ledImage(double x, double y, std::uint32_t noise_seed) {
  drivers::ColorImage img = uniformImage(640, 480, 60, 70, 80);
  addGaussian(img, x, y, 0.9, 60, 60, 500);
  addNoise(img, 2, noise_seed);
  return img;
}

TEST(BlobCentre, FindsASubPixelCentreWhereverTheCandidateIsNearIt) {
  drivers::ColorImage img = uniformImage(640, 480, 100, 100, 100);
  drawLaserSpot(img, 200.3, 150.7);
  const auto at = blobCentre(img, {200.0, 151.0}, 4, 24.0);
  ASSERT_TRUE(at.has_value());
  EXPECT_NEAR(at->x(), 200.3, 0.05);
  EXPECT_NEAR(at->y(), 150.7, 0.05);
  // The window is anchored at the brightest pixel, so a detector's jitter of a pixel or two
  // does not move the measured centre at all.
  for (const Eigen::Vector2d& offset : {Eigen::Vector2d(-2, 0), Eigen::Vector2d(1, 2),
                                        Eigen::Vector2d(2, -1), Eigen::Vector2d(0.4, -0.4)}) {
    const auto c = blobCentre(img, Eigen::Vector2d(200.3, 150.7) + offset, 4, 24.0);
    ASSERT_TRUE(c.has_value()) << offset.transpose();
    EXPECT_DOUBLE_EQ(c->x(), at->x()) << offset.transpose();
    EXPECT_DOUBLE_EQ(c->y(), at->y()) << offset.transpose();
  }
}

TEST(BlobCentre, NothingOutsideTheImageOnAFlatImageOrAMalformedOne) {
  drivers::ColorImage img = uniformImage(64, 48, 100, 100, 100);
  EXPECT_FALSE(blobCentre(img, {30.0, 20.0}, 4, 24.0).has_value());  // no contrast
  addGaussian(img, 30.0, 20.0, 1.0, 30, 30, 30);                     // a rise of 90 in the sum
  EXPECT_TRUE(blobCentre(img, {30.0, 20.0}, 4, 24.0).has_value());
  EXPECT_FALSE(blobCentre(img, {30.0, 20.0}, 4, 200.0).has_value());  // fainter than asked
  EXPECT_FALSE(blobCentre(img, {-1.0, 20.0}, 4, 24.0).has_value());
  EXPECT_FALSE(blobCentre(img, {30.0, 48.0}, 4, 24.0).has_value());
  EXPECT_FALSE(blobCentre(img, {std::nan(""), 20.0}, 4, 24.0).has_value());
  img.bgr.pop_back();
  EXPECT_FALSE(blobCentre(img, {30.0, 20.0}, 4, 24.0).has_value());
}

// A lit edge that grows brighter along its length (a tile's bevel, an object's rim): no blob,
// and a window on it walks uphill step by step.
drivers::ColorImage ridgeImage(std::uint32_t noise_seed) {
  drivers::ColorImage img = uniformImage(640, 480, 60, 60, 60);
  for (int x = 120; x <= 280; ++x) {
    const double rise = 40.0 + 0.5 * (x - 120);  // per channel, 40 .. 120 levels
    for (int y = 146; y <= 156; ++y) {
      const double k = std::exp(-(y - 151.0) * (y - 151.0) / (2.0 * 1.2 * 1.2));
      std::uint8_t* p = &img.bgr[(static_cast<std::size_t>(y) * img.width + x) * 3];
      for (int c = 0; c < 3; ++c) p[c] = static_cast<std::uint8_t>(60.0 + rise * k);
    }
  }
  if (noise_seed != 0) addNoise(img, 2, noise_seed);
  return img;
}

TEST(BlobCentre, OnARidgeTheCentreIsWhereTheSearchStarted) {
  // No blob: the window walks uphill along the edge, and stops where its 4 steps end.
  const drivers::ColorImage ridge = ridgeImage(0);
  const auto a = blobCentre(ridge, {229.0, 151.0}, 4, 24.0);
  const auto b = blobCentre(ridge, {231.0, 151.0}, 4, 24.0);
  ASSERT_TRUE(a && b);
  EXPECT_GT(std::abs(a->x() - b->x()), 1.0);
}

// The ridge's centre is where the window's steps end, and noise and the detector's pixel move
// where they start: before, its "centre" jumped by a pixel and more between frames of a still
// picture, the filter called it live in every frame, and such a candidate on tiles held a false
// 1 s dwell on the laser-off clip 8121/32 (`classical`). Measured from where the followed
// light's window was, it stays put.
TEST(SteadyLightFilter, ACandidateOnARidgeIsDroppedThoughItsCentreDependsOnTheStart) {
  SteadyLightFilter filter;  // 0.5 s
  std::mt19937 jitter(5);
  std::uniform_int_distribution<int> px(-1, 1);
  int kept = 0, kept_late = 0;
  for (int k = 0; k < 60; ++k) {
    const drivers::ColorImage img = ridgeImage(200 + k);
    std::vector<SpotCandidate> c{{{230.0 + px(jitter), 151.0 + px(jitter)}, 0.8, 2.0}};
    filter.filter(img, frameStamp(k), c);
    kept += static_cast<int>(c.size());
    if (k >= 20) kept_late += static_cast<int>(c.size());
  }
  EXPECT_LE(kept, 17);  // about the first 0.5 s
  EXPECT_EQ(kept_late, 0);
}

// A followed light's centre is measured from where its window was; a spot that comes to rest
// beside it (5 px away: both in one window) is still measured as itself, and stays live.
TEST(SteadyLightFilter, ASpotBesideAFollowedLightIsNotTakenForIt) {
  SteadyLightFilter filter;
  std::mt19937 tremor(9);
  std::uniform_real_distribution<double> d(-0.8, 0.8);
  int spot_kept = 0, led_kept_late = 0;
  for (int k = 0; k < 90; ++k) {
    drivers::ColorImage img = uniformImage(640, 480, 60, 70, 80);
    addGaussian(img, 300.4, 200.6, 0.9, 60, 60, 500);  // the LED, there all along
    std::vector<SpotCandidate> c{{{300.4, 200.6}, 0.9, 1.5}};
    const bool spot = k >= 30;
    const Eigen::Vector2d at(305.2 + d(tremor), 200.3 + d(tremor));
    if (spot) {
      addGaussian(img, at.x(), at.y(), 1.0, 200, 200, 400);
      c.push_back({at, 0.95, 2.0});
    }
    addNoise(img, 2, 300 + k);
    filter.filter(img, frameStamp(k), c);
    for (const SpotCandidate& s : c) {
      if (spot && (s.pixel - at).norm() < 1e-9) ++spot_kept;
      if (k >= 30 && (s.pixel - Eigen::Vector2d(300.4, 200.6)).norm() < 1e-9) ++led_kept_late;
    }
  }
  EXPECT_EQ(spot_kept, 60);
  // The LED itself: 5 px is inside its window, so the trembling spot moves its centroid too,
  // and it is live while the spot is there (as before: nothing a single window can separate).
  EXPECT_GT(led_kept_late, 0);
}

TEST(SteadyLightFilter, ASteadyLightIsDroppedOnceSteadyForTheSetTime) {
  SteadyLightFilter filter;  // 0.1 px for 0.5 s
  std::mt19937 jitter(7);
  std::uniform_real_distribution<double> px(-1.0, 1.0);  // the detector's own jitter
  for (int k = 0; k < 60; ++k) {
    const drivers::ColorImage img = ledImage(300.4, 200.6, 100 + k);
    const Eigen::Vector2d given(300.4 + px(jitter), 200.6 + px(jitter));
    std::vector<SpotCandidate> c{{given, 0.9, 1.5}};
    filter.filter(img, frameStamp(k), c);
    if (frameStamp(k) < milliseconds(500)) {
      EXPECT_EQ(c.size(), 1u) << "frame " << k;
      EXPECT_EQ(filter.removedLastFrame(), 0u);
      EXPECT_TRUE(filter.removedPixels().empty());
    } else {
      EXPECT_TRUE(c.empty()) << "frame " << k;
      EXPECT_EQ(filter.removedLastFrame(), 1u);
      ASSERT_EQ(filter.removedPixels().size(), 1u);
      EXPECT_EQ(filter.removedPixels()[0], given);  // the candidate's pixel, as given
    }
  }
}

TEST(SteadyLightFilter, AFrozenImageWithFreshStampsIsDropped) {
  // A camera that keeps sending the same picture under new stamps: the spot in it is as still
  // as a light, and must not dwell into a selection.
  drivers::ColorImage img = uniformImage(640, 480, 90, 90, 90);
  drawLaserSpot(img, 320.2, 240.9);
  SteadyLightFilter filter;
  std::vector<SpotCandidate> c;
  for (int k = 0; k <= 16; ++k) {
    c = {{{320.0, 241.0}, 0.95, 3.0}};
    filter.filter(img, frameStamp(k), c);
  }
  EXPECT_TRUE(c.empty());
}

TEST(SteadyLightFilter, ATremblingSpotIsNeverDropped) {
  // Tremor of a resting head: 0.5, 0.3 and 0.2 of 0.6 px at 0.6, 2 and 8 Hz, a fifth of the
  // simulated user's 3 mrad bound at 1 m.
  SteadyLightFilter filter;
  for (int k = 0; k < 150; ++k) {
    const double t = 0.033 * k;
    auto wave = [&](double phase) {
      return 0.6 * (0.5 * std::sin(2 * kPi * 0.6 * t + phase) +
                    0.3 * std::sin(2 * kPi * 2.0 * t + 2 * phase) +
                    0.2 * std::sin(2 * kPi * 8.0 * t + 3 * phase));
    };
    const double x = 250.0 + wave(0.0);
    const double y = 300.0 + wave(1.3);
    drivers::ColorImage img = uniformImage(640, 480, 90, 90, 90);
    drawLaserSpot(img, x, y);
    addNoise(img, 2, 500 + k);
    std::vector<SpotCandidate> c{{{std::round(x), std::round(y)}, 0.9, 3.0}};
    filter.filter(img, frameStamp(k), c);
    ASSERT_EQ(c.size(), 1u) << "frame " << k;
  }
}

TEST(SteadyLightFilter, OnlyTheSteadyOneOfTwoIsDroppedAndOrderIsKept) {
  SteadyLightFilter filter;
  std::vector<SpotCandidate> c;
  for (int k = 0; k < 20; ++k) {
    drivers::ColorImage img = ledImage(100.0, 100.0, 900 + k);
    const double x = 400.0 + 1.5 * std::sin(0.9 * k);  // a spot wandering by a pixel or two
    drawLaserSpot(img, x, 300.0);
    c = {{{400.0, 300.0}, 0.95, 3.0}, {{100.0, 100.0}, 0.9, 1.5}, {{x, 300.0}, 0.6, 3.0}};
    filter.filter(img, frameStamp(k), c);
  }
  ASSERT_EQ(c.size(), 2u);
  EXPECT_DOUBLE_EQ(c[0].confidence, 0.95);
  EXPECT_DOUBLE_EQ(c[1].confidence, 0.6);
  EXPECT_EQ(filter.removedLastFrame(), 1u);
}

TEST(SteadyLightFilter, ALightThatMovesIsLiveAgainAndSteadyAgainLater) {
  SteadyLightFilter filter;
  std::vector<SpotCandidate> c;
  auto step = [&](int k, double x) {
    const drivers::ColorImage img = ledImage(x, 200.0, 300 + k);
    c = {{{x, 200.0}, 0.9, 1.5}};
    filter.filter(img, frameStamp(k), c);
    return c.size();
  };
  int k = 0;
  for (; k < 20; ++k) step(k, 300.0);
  EXPECT_EQ(step(k++, 300.0), 0u);
  EXPECT_EQ(step(k++, 301.0), 1u);  // it moved by a pixel: live from this frame
  const int moved = k - 1;
  for (; frameStamp(k) - frameStamp(moved) < milliseconds(500); ++k) {
    EXPECT_EQ(step(k, 301.0), 1u) << "frame " << k;
  }
  EXPECT_EQ(step(k, 301.0), 0u);
}

TEST(SteadyLightFilter, ALightNotSeenForTheForgetTimeStartsAgain) {
  SteadyLightFilter filter;
  std::vector<SpotCandidate> c;
  int k = 0;
  for (; k < 20; ++k) {
    c = {{{300.0, 200.0}, 0.9, 1.5}};
    filter.filter(ledImage(300.0, 200.0, k), frameStamp(k), c);
  }
  EXPECT_TRUE(c.empty());
  // 0.8 s without it (the detector missed it), then back: still the same steady light.
  k += 24;
  c = {{{300.0, 200.0}, 0.9, 1.5}};
  filter.filter(ledImage(300.0, 200.0, k), frameStamp(k), c);
  EXPECT_TRUE(c.empty());
  // 1.2 s without it: forgotten, so it must be steady for 0.5 s again.
  k += 36;
  c = {{{300.0, 200.0}, 0.9, 1.5}};
  filter.filter(ledImage(300.0, 200.0, k), frameStamp(k), c);
  EXPECT_EQ(c.size(), 1u);
}

TEST(SteadyLightFilter, ZeroTimeTurnsItOffAndResetForgets) {
  SteadyLightFilter off(SteadyLightParams{.steady_for_s = 0.0});
  SteadyLightFilter on;
  std::vector<SpotCandidate> a;
  std::vector<SpotCandidate> b;
  for (int k = 0; k < 30; ++k) {
    const drivers::ColorImage img = ledImage(300.0, 200.0, k);
    a = {{{300.0, 200.0}, 0.9, 1.5}};
    b = a;
    off.filter(img, frameStamp(k), a);
    on.filter(img, frameStamp(k), b);
  }
  EXPECT_EQ(a.size(), 1u);
  EXPECT_TRUE(b.empty());
  on.reset();
  b = {{{300.0, 200.0}, 0.9, 1.5}};
  on.filter(ledImage(300.0, 200.0, 31), frameStamp(31), b);
  EXPECT_EQ(b.size(), 1u);
}

TEST(SteadyLightFilter, RejectsBadParameters) {
  auto message = [](const SteadyLightParams& p) {
    try {
      SteadyLightFilter f(p);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no exception");
  };
  EXPECT_NE(message({.steady_for_s = -1.0}).find("got -1, 0.1"), std::string::npos);
  EXPECT_NE(message({.steady_px = 0.0}).find("SteadyLightFilter"), std::string::npos);
  EXPECT_NE(message({.match_px = -2.0}).find("-2"), std::string::npos);
  EXPECT_NE(message({.forget_s = 0.0}).find("forget_s"), std::string::npos);
  EXPECT_NE(message({.window_half_px = 0}).find("window_half_px in 1..16"), std::string::npos);
  EXPECT_NE(message({.window_half_px = 17}).find("17"), std::string::npos);
  EXPECT_NE(message({.min_contrast = -1.0}).find("min_contrast"), std::string::npos);
  EXPECT_NE(message({.faint_still_ratio = 0.9}).find("0.9, 2.2, 4 and 0.25"), std::string::npos);
  EXPECT_NE(message({.faint_moved_ratio = 1.2}).find("faint_still_ratio <"), std::string::npos);
  EXPECT_NE(message({.faint_moved_ratio = HUGE_VAL}).find(", inf, 4 and 0.25"), std::string::npos);
  EXPECT_NE(message({.level_rule_ratio = -1.0}).find("level_rule_ratio >= 0"), std::string::npos);
  EXPECT_NE(message({.level_rule_ratio = HUGE_VAL}).find(", inf and 0.25"), std::string::npos);
  EXPECT_NE(message({.level_rule_min_change = 1.5}).find("level_rule_min_change in 0..1"),
            std::string::npos);
  EXPECT_NO_THROW(SteadyLightFilter(SteadyLightParams{.steady_for_s = 0.0}));
}

// A light whose level changes: an LED on standby pulsing over 3 s between a tenth and full.
// Its centroid moves by a few tenths of a pixel as pixels pass the halfway mark, so by its
// centre it is live whenever the level changes; its pixels show that only the level did.
int pulsingLightKept(const SteadyLightParams& params, int frames, double move_px = 0.0,
                     bool twice = false) {
  SteadyLightFilter filter(params);
  int kept = 0;
  for (int k = 0; k < frames; ++k) {
    const double level = 0.1 + 0.9 * 0.5 * (1.0 - std::cos(2.0 * kPi * k / 90.0));
    // move_px: the same light also moving to and fro along x at 8 Hz (a pointer's tremor).
    const double x = 320.3 + move_px * std::sin(2.0 * kPi * 8.0 * k / 30.0 + 0.4);
    drivers::ColorImage img = uniformImage(640, 480, 60, 70, 80);
    addGaussian(img, x, 200.6, 1.2, 40 * level, 40 * level, 400 * level);
    addNoise(img, 3, 700 + k);
    std::vector<SpotCandidate> c{{{std::round(x), 200.6}, 0.9, 1.5}};
    // twice: the detector puts a second candidate on the same light, a pixel off.
    if (twice) c.push_back({{std::round(x) + 1.0, 200.6}, 0.6, 1.5});
    filter.filter(img, frameStamp(k), c);
    if (k >= 20) kept += static_cast<int>(c.size());  // after its first steady_for_s
  }
  return kept;
}

TEST(SteadyLightFilter, ALightThatOnlyChangesItsLevelIsDroppedByItsPixels) {
  // 160 frames after the first 20 (0.66 s): dropped in nearly all of them.
  EXPECT_LE(pulsingLightKept({}, 180), 16);
  // A second candidate on the same light goes with it.
  EXPECT_LE(pulsingLightKept({}, 180, 0.0, true), 32);
  // By its centre alone it is live for most of the rise and the fall.
  SteadyLightParams centre_only;
  centre_only.level_rule_ratio = 0.0;
  EXPECT_GE(pulsingLightKept(centre_only, 180), 60);
}

TEST(SteadyLightFilter, ASpotThatMovesAlongOneLineIsNoLightWhateverItsLevelDoes) {
  // A fifth of a pixel to and fro along x, level steady or pulsing: live in every frame.
  SteadyLightFilter filter;
  for (int k = 0; k < 150; ++k) {
    const double x = 250.4 + 0.2 * std::sin(2.0 * kPi * 8.0 * k / 30.0);
    drivers::ColorImage img = uniformImage(640, 480, 90, 90, 90);
    drawLaserSpot(img, x, 300.0);
    addNoise(img, 2, 800 + k);
    std::vector<SpotCandidate> c{{{250.0, 300.0}, 0.9, 3.0}};
    filter.filter(img, frameStamp(k), c);
    ASSERT_EQ(c.size(), 1u) << "frame " << k;
  }
  EXPECT_EQ(pulsingLightKept({}, 180, 0.3), 160);
}

// A faint static light on a textured surface: its peak rises 15 levels of the channel sum,
// too little for a centroid, so its patch is what tells it is still.
drivers::ColorImage faintLightImage(double x, double y, std::uint32_t noise_seed) {
  drivers::ColorImage img = uniformImage(640, 480, 110, 120, 130);
  for (int k = 0; k < 40; ++k) fillRect(img, 8 * k, 0, 8 * k + 3, 479, 100, 112, 122);  // stripes
  addGaussian(img, x, y, 1.6, 0, 3, 12);
  addNoise(img, 2, noise_seed);
  return img;
}

TEST(SteadyLightFilter, AFaintSteadyLightIsDroppedByItsPatchAndLiveAgainWhenItMoves) {
  SteadyLightFilter filter;  // 0.5 s
  std::mt19937 jitter(3);
  std::uniform_int_distribution<int> px(-1, 1);  // the detector's pixel wanders over the blob
  std::vector<SpotCandidate> c;
  auto step = [&](int k, double x) {
    const drivers::ColorImage img = faintLightImage(x, 201.0, 40 + k);
    c = {{{x + px(jitter), 201.0 + px(jitter)}, 0.7, 1.0}};
    EXPECT_FALSE(blobCentre(img, c[0].pixel, 4, 24.0).has_value()) << "frame " << k;
    filter.filter(img, frameStamp(k), c);
    return c.size();
  };
  int kept = 0;
  int k = 0;
  for (; k < 40; ++k) kept += static_cast<int>(step(k, 321.0));
  EXPECT_EQ(kept, 16);  // frames 0..15, less than 0.5 s after it appeared
  // Moved by 3 px: its patch changed, so it is live again and must be still another 0.5 s.
  const int moved = k;
  kept = 0;
  for (; k < moved + 30; ++k) kept += static_cast<int>(step(k, 324.0));
  EXPECT_EQ(kept, 16);
}

TEST(SteadyLightFilter, AFaintSpotMovedByTremorIsNeverDropped) {
  // A faint spot (peak 20 levels of the channel sum) of a resting head moving by about a pixel
  // and a half, as the simulated user's 3 mrad tremor bound does at table distances.
  SteadyLightFilter filter;
  for (int k = 0; k < 90; ++k) {
    const double t = 0.033 * k;
    const double x = 250.0 + 1.5 * std::sin(2 * kPi * 0.7 * t) + 0.4 * std::sin(2 * kPi * 8 * t);
    const double y = 300.0 + 1.2 * std::sin(2 * kPi * 0.5 * t + 1.0);
    drivers::ColorImage img = uniformImage(640, 480, 90, 90, 90);
    addGaussian(img, x, y, 2.0, 2, 2, 16);
    addNoise(img, 1, 700 + k);
    std::vector<SpotCandidate> c{{{std::round(x), std::round(y)}, 0.6, 2.0}};
    ASSERT_FALSE(blobCentre(img, c[0].pixel, 4, 24.0).has_value()) << "frame " << k;
    filter.filter(img, frameStamp(k), c);
    ASSERT_EQ(c.size(), 1u) << "frame " << k;
  }
}

TEST(SteadyLightFilter, AFaintLightInAFrozenNoiselessPictureIsDropped) {
  // Nothing changes at all, not even noise: the core and the ring both change by nothing,
  // which is still.
  drivers::ColorImage img = uniformImage(640, 480, 90, 90, 90);
  addGaussian(img, 100.0, 50.0, 1.5, 0, 0, 12);
  SteadyLightFilter filter;
  std::vector<SpotCandidate> c;
  for (int k = 0; k <= 16; ++k) {
    c = {{{100.0, 50.0}, 0.8, 1.0}};
    filter.filter(img, frameStamp(k), c);
  }
  EXPECT_TRUE(c.empty());
}

TEST(SteadyLightFilter, AFaintSteadyLightAtTheImageBorderIsDroppedToo) {
  // At the right border the image holds half of each window, enough to tell noise from change.
  SteadyLightFilter filter;
  std::vector<SpotCandidate> c;
  int kept = 0;
  for (int k = 0; k < 30; ++k) {
    drivers::ColorImage img = uniformImage(640, 480, 90, 90, 90);
    addGaussian(img, 639.0, 240.0, 1.5, 0, 0, 12);
    addNoise(img, 2, 60 + k);
    c = {{{639.0, 240.0}, 0.8, 1.0}};
    filter.filter(img, frameStamp(k), c);
    kept += static_cast<int>(c.size());
  }
  EXPECT_EQ(kept, 16);
}

// On the simulated camera: a red LED on the table is steady to well under the threshold with
// sensor noise, and the laser spot of the simulated user resting on the table (3 mrad tremor)
// is not.
TEST(SteadyLightFilter, RenderedLedIsDroppedAndRenderedRestingSpotIsNot) {
  using namespace laserbt::drivers::sim;
  ReferenceSceneOptions options;
  options.objects = false;
  Scene scene = makeReferenceScene(options);
  const Eigen::Vector3d led_at(0.35, 0.15, 0.003);
  scene.add(Primitive::sphere(led_at, 0.003, Material::led({6.0, 0.4, 0.3})));
  CameraRenderer renderer{CameraParams{}};
  const drivers::CameraIntrinsics& K = renderer.params().intrinsics;
  const Eigen::Vector3d led_c = renderer.params().X_BaseCamera.inverse() * led_at;
  const Eigen::Vector2d led_px(K.fx * led_c.x() / led_c.z() + K.cx,
                               K.fy * led_c.y() / led_c.z() + K.cy);

  const Eigen::Vector3d target(0.5, -0.1, 0.0);
  world::SimulatedUser user(world::UserParams{}, {}, target, 11);
  std::mt19937_64 rng(31);
  SteadyLightFilter filter;
  RenderedFrame f;
  int led_kept = 0;
  int spot_kept = 0;
  const int frames = 36;  // 1.2 s
  for (int k = 0; k < frames; ++k) {
    const Timestamp t = frameStamp(k);
    const auto hit = castRay(scene, user.head(), user.laserDirection(t), 5.0);
    ASSERT_TRUE(hit.has_value());
    LaserSpot spot;
    spot.point = hit->point;
    spot.normal = hit->normal;
    spot.emitter = user.head();
    renderer.render(scene, spot, rng, f);
    ASSERT_TRUE(f.spot.visible);
    std::vector<SpotCandidate> c{{{std::round(f.spot.x), std::round(f.spot.y)}, 0.9, 3.0},
                                 {{std::round(led_px.x()), std::round(led_px.y())}, 0.8, 1.5}};
    filter.filter(f.frame.color, t, c);
    for (const SpotCandidate& s : c) {
      (s.confidence == 0.9 ? spot_kept : led_kept) += 1;
    }
  }
  EXPECT_EQ(spot_kept, frames);
  // Kept while it has been steady for less than 0.5 s (frames 0..15), dropped after.
  EXPECT_EQ(led_kept, 16);
}

}  // namespace
}  // namespace laserbt::perception
