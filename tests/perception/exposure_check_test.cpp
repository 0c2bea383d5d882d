#include "perception/exposure_check.h"

#include <gtest/gtest.h>

#include <random>
#include <stdexcept>

#include "drivers/sim/dataset.h"

namespace laserbt::perception {
namespace {

drivers::ColorImage flat(int width, int height, std::uint8_t level) {
  drivers::ColorImage image;
  image.width = width;
  image.height = height;
  image.bgr.assign(3u * width * height, level);
  return image;
}

// Paints the first `rows` rows (every channel) at `level`.
void paintRows(drivers::ColorImage& image, int rows, std::uint8_t level) {
  std::fill(image.bgr.begin(), image.bgr.begin() + 3 * image.width * rows, level);
}

TEST(ExposureCheck, SrgbLevelsOfLinearLight) {
  EXPECT_EQ(srgbLevel(0.0), 0);
  EXPECT_EQ(srgbLevel(-1.0), 0);
  EXPECT_EQ(srgbLevel(1.0), 255);
  EXPECT_EQ(srgbLevel(3.0), 255);
  EXPECT_EQ(srgbLevel(0.7), 218);  // 1.055 * 0.7^(1/2.4) - 0.055 = 0.854
  EXPECT_EQ(srgbLevel(0.5), 188);
  EXPECT_EQ(srgbLevel(0.002), 7);  // the linear toe: 12.92 * 0.002 * 255 = 6.6
}

TEST(ExposureCheck, BrightLevelIsWhereTheBrightestTwoPercentBegin) {
  drivers::ColorImage image = flat(200, 100, 100);
  ExposureReading r = readExposure(image);
  EXPECT_EQ(r.samples, 100 * 50);
  EXPECT_EQ(r.bright_level, 100);
  EXPECT_EQ(r.clipped_share, 0.0);

  // 4 of 100 rows clipped: 4 % of the picture, more than the brightest 2 %.
  paintRows(image, 4, 252);
  r = readExposure(image);
  EXPECT_EQ(r.bright_level, 252);
  EXPECT_NEAR(r.clipped_share, 0.04, 1e-12);

  // 1 % of the picture: a lamp or a glint, not the picture's exposure.
  image = flat(200, 200, 100);
  paintRows(image, 2, 255);  // rows 0 and 1: only row 0 is read, 1 of 100 rows read
  r = readExposure(image);
  EXPECT_EQ(r.bright_level, 100);
  EXPECT_NEAR(r.clipped_share, 0.01, 1e-12);

  // The largest channel counts for the level; all three for clipping.
  image = flat(200, 100, 40);
  for (std::size_t i = 2; i < image.bgr.size(); i += 3) image.bgr[i] = 254;  // R only
  r = readExposure(image);
  EXPECT_EQ(r.bright_level, 254);
  EXPECT_EQ(r.clipped_share, 0.0);

  drivers::ColorImage broken = flat(10, 10, 255);
  broken.bgr.pop_back();
  r = readExposure(broken);
  EXPECT_EQ(r.samples, 0);
  EXPECT_EQ(r.bright_level, 0);
}

TEST(ExposureCheck, WatchSaysWhenTheVerdictChangesWithHysteresis) {
  ExposureWatch watch;  // over-exposed at 250, fine again at 245
  const auto reading = [](int level) {
    ExposureReading r;
    r.bright_level = level;
    r.samples = 1;
    return r;
  };
  using Change = ExposureWatch::Change;
  EXPECT_EQ(watch.update(reading(240)), Change::kNone);
  EXPECT_EQ(watch.update(reading(250)), Change::kBecameOverexposed);
  EXPECT_TRUE(watch.overexposed());
  EXPECT_EQ(watch.update(reading(255)), Change::kNone);
  EXPECT_EQ(watch.update(reading(247)), Change::kNone);  // between the two levels: no flip
  EXPECT_TRUE(watch.overexposed());
  EXPECT_EQ(watch.update(reading(245)), Change::kRecovered);
  EXPECT_FALSE(watch.overexposed());
  EXPECT_EQ(watch.update(reading(249)), Change::kNone);
  EXPECT_EQ(watch.update(ExposureReading{}), Change::kNone);  // no picture: no verdict
  EXPECT_THROW(ExposureWatch(250, 250), std::invalid_argument);
  EXPECT_THROW(ExposureWatch(256, 200), std::invalid_argument);
}

// The simulated camera in bright light: the hard sets' auto exposure (white paper just below
// clipping) reads as over-exposed; the exposure laserbt's camera is meant to run at does not,
// and its bright level is near the white paper level it aims at.
TEST(ExposureCheck, RenderedPaperInBrightLightAtTheTwoExposures) {
  using namespace laserbt::drivers::sim;
  CameraRenderer renderer{CameraParams{}};
  drivers::sim::SceneConditions c;
  c.surface = Surface::kWhite;
  c.ambient = 0.6;
  c.key = 0.9;
  c.placement = SpotPlacement::kOff;
  c.leds = 0;
  c.exposure = 1.0 / (0.85 * (c.ambient + c.key));  // the hard sets' auto exposure
  std::mt19937_64 rng(3);
  const RenderedFrame full = renderConditions(c, renderer, rng);
  applyExposureTarget(c, kWhitePaperExposure);
  rng.seed(3);
  const RenderedFrame dark = renderConditions(c, renderer, rng);

  const ExposureReading at_full = readExposure(full.frame.color);
  const ExposureReading at_target = readExposure(dark.frame.color);
  ExposureWatch watch;
  EXPECT_GE(at_full.bright_level, 250);
  EXPECT_EQ(watch.update(at_full), ExposureWatch::Change::kBecameOverexposed);
  EXPECT_NEAR(at_target.bright_level, srgbLevel(kWhitePaperExposure), 12);
  EXPECT_EQ(watch.update(at_target), ExposureWatch::Change::kRecovered);
  EXPECT_LT(at_target.clipped_share, 0.001);
}

}  // namespace
}  // namespace laserbt::perception
