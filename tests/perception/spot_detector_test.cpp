#include "perception/spot_detector.h"

#include <gtest/gtest.h>

#include "synthetic_images.h"

namespace laserbt::perception {
namespace {

using testing::drawLaserSpot;
using testing::uniformImage;

TEST(SpotDetector, FactoryKnowsTheDetectorsByName) {
  EXPECT_EQ(makeSpotDetector("classical")->name(), "classical");
  EXPECT_EQ(makeSpotDetector("hsv_baseline")->name(), "hsv_baseline");
  try {
    makeSpotDetector("magic");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(),
                 "unknown spot detector 'magic'; known: classical, hsv_baseline, learned, "
                 "learned:PATH, combined, combined:PATH, any of these four with "
                 "',verifier=PATH|none' and/or '+motion', yolov5:PATH");
  }
}

TEST(SpotDetector, InvalidImagesAreReportedAsValues) {
  for (const std::string name : {"classical", "hsv_baseline"}) {
    auto d = makeSpotDetector(name);
    std::vector<SpotCandidate> c{SpotCandidate{}};
    drivers::ColorImage bad = uniformImage(64, 48, 0, 0, 0);
    bad.bgr.pop_back();
    EXPECT_EQ(d->detect(bad, c), DetectStatus::kInvalidImage) << name;
    EXPECT_TRUE(c.empty());
    EXPECT_EQ(d->detect(drivers::ColorImage{}, c), DetectStatus::kInvalidImage) << name;
  }
}

// "classical" by name is the classical detector with its documented defaults (the shipped
// depth-2 tree model): same candidates, bit for bit, as makeClassicalDetector().
TEST(SpotDetector, ClassicalByNameUsesTheDefaultParameters) {
  auto by_name = makeSpotDetector("classical");
  auto direct = makeClassicalDetector();
  auto img = uniformImage(640, 480, 120, 125, 130);
  testing::addNoise(img, 3, 29);
  testing::fillRect(img, 400, 50, 470, 120, 20, 20, 220);
  drawLaserSpot(img, 250.5, 300.25);
  std::vector<SpotCandidate> a, b;
  ASSERT_EQ(by_name->detect(img, a), DetectStatus::kOk);
  ASSERT_EQ(direct->detect(img, b), DetectStatus::kOk);
  ASSERT_FALSE(a.empty());
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].pixel, b[i].pixel) << i;
    EXPECT_EQ(a[i].confidence, b[i].confidence) << i;
  }
  EXPECT_NEAR(a[0].pixel.x(), 250.5, 0.5);
  EXPECT_NEAR(a[0].pixel.y(), 300.25, 0.5);
  EXPECT_FALSE(ClassicalDetectorParams{}.model.empty());
}

TEST(SpotDetector, HsvBaselineFindsAPlainSpotAndIsFooledByARedObject) {
  auto d = makeHsvBaselineDetector();
  auto img = uniformImage(640, 480, 90, 110, 120);
  drawLaserSpot(img, 300.0, 200.0);
  std::vector<SpotCandidate> c;
  ASSERT_EQ(d->detect(img, c), DetectStatus::kOk);
  ASSERT_EQ(c.size(), 1u);
  EXPECT_NEAR(c[0].pixel.x(), 300.0, 1.5);
  EXPECT_NEAR(c[0].pixel.y(), 200.0, 1.5);
  // A large bright red object wins the largest-contour rule: the baseline's known weakness.
  testing::fillRect(img, 400, 300, 470, 360, 30, 30, 230);
  ASSERT_EQ(d->detect(img, c), DetectStatus::kOk);
  ASSERT_EQ(c.size(), 1u);
  EXPECT_NEAR(c[0].pixel.x(), 435.0, 1.0);
}

}  // namespace
}  // namespace laserbt::perception
