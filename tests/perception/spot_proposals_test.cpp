#include "perception/spot_proposals.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "drivers/sim/camera_renderer.h"
#include "drivers/sim/dataset.h"
#include "synthetic_images.h"
#include "tests/error_message.h"

namespace laserbt::perception {
namespace {

using namespace laserbt::perception::testing;

std::string errorOf(const ProposalRankerModel& m, const SpotProposalParams& p = {}) {
  return test_support::errorOf([&] { SpotProposer proposer(m, p); });
}

TEST(SpotProposer, RejectsInconsistentModelsAndParameters) {
  EXPECT_EQ(errorOf(defaultProposalRankerModel()), "");
  ProposalRankerModel m = defaultProposalRankerModel();
  m.mean.pop_back();
  EXPECT_EQ(errorOf(m), "spot proposals: ranker model needs 15 means and scales, got 14 and 15");
  m = defaultProposalRankerModel();
  m.layers[0].weights.pop_back();
  EXPECT_EQ(errorOf(m).rfind("spot proposals: ranker model layer shapes are inconsistent", 0), 0u);
  m = defaultProposalRankerModel();
  m.layers.pop_back();
  EXPECT_EQ(errorOf(m), "spot proposals: ranker model must end in one output");
  m = defaultProposalRankerModel();
  m.scale[3] = 0.0f;
  EXPECT_EQ(errorOf(m), "spot proposals: ranker model scales must be > 0");
  EXPECT_EQ(errorOf(defaultProposalRankerModel(), {.background_window_px = 4}),
            "spot proposals: background_window_px must be odd and >= 3, got 4");
}

// tools/train_proposal_ranker.py writes the model twice, as JSON for the Python tools and as
// C++ source; both must hold the same numbers (mean, scale, then each layer's weights row by
// row and its bias).
TEST(SpotProposer, CompiledRankerEqualsTheCheckedInJson) {
  const std::string path = std::string(LASERBT_PERCEPTION_MODELS_DIR) + "/proposal_ranker.json";
  std::ifstream in(path);
  ASSERT_TRUE(in) << path;
  const nlohmann::json j = nlohmann::json::parse(in);
  std::vector<double> numbers;
  const auto append = [&](const nlohmann::json& values) {
    for (const auto& v : values) numbers.push_back(v.get<double>());
  };
  append(j.at("mean"));
  append(j.at("scale"));
  for (const auto& layer : j.at("layers")) {
    for (const auto& row : layer.at("weights")) append(row);
    append(layer.at("bias"));
  }
  const ProposalRankerModel m = defaultProposalRankerModel();
  std::vector<float> compiled(m.mean.begin(), m.mean.end());
  compiled.insert(compiled.end(), m.scale.begin(), m.scale.end());
  for (const auto& l : m.layers) {
    compiled.insert(compiled.end(), l.weights.begin(), l.weights.end());
    compiled.insert(compiled.end(), l.bias.begin(), l.bias.end());
  }
  ASSERT_EQ(numbers.size(), compiled.size());
  for (std::size_t i = 0; i < compiled.size(); ++i) {
    ASSERT_EQ(static_cast<float>(numbers[i]), compiled[i]) << "value " << i;
  }
}

TEST(SpotProposer, FlatOrInvalidImageGivesNothing) {
  SpotProposer proposer(defaultProposalRankerModel(), {});
  std::vector<std::array<int, 2>> out{{1, 1}};
  proposer.propose(uniformImage(640, 480, 90, 100, 110), 8, out);
  EXPECT_TRUE(out.empty());
  EXPECT_EQ(proposer.lastCandidateCount(), 0);
  drivers::ColorImage bad = uniformImage(8, 8, 0, 0, 0);
  bad.bgr.pop_back();
  out = {{1, 1}};
  proposer.propose(bad, 8, out);
  EXPECT_TRUE(out.empty());
}

// A laser spot among distractors a top-hat also responds to: white squares (large bright
// areas), red printed dots, small grey-white glints, all on a noisy table.
TEST(SpotProposer, LaserSpotAmongDistractorsIsTheFirstProposal) {
  auto img = uniformImage(640, 480, 70, 85, 100);
  std::mt19937 rng(11);
  std::uniform_int_distribution<int> px(30, 610), py(30, 450);
  for (int i = 0; i < 12; ++i) {
    const int x = px(rng), y = py(rng);
    fillRect(img, x - 10, y - 10, x + 10, y + 10, 235, 235, 235);
  }
  for (int i = 0; i < 12; ++i) addGaussian(img, px(rng), py(rng), 3.0, 20, 20, 110);
  for (int i = 0; i < 12; ++i) addGaussian(img, px(rng), py(rng), 1.0, 60, 60, 60);
  addNoise(img, 4, 5);
  const double sx = 401.0, sy = 233.0;
  drawLaserSpot(img, sx, sy);
  SpotProposer proposer(defaultProposalRankerModel(), {});
  std::vector<std::array<int, 2>> out;
  proposer.propose(img, 8, out);
  ASSERT_EQ(out.size(), 8u);
  EXPECT_GT(proposer.lastCandidateCount(), 8);
  EXPECT_LE(std::hypot(out[0][0] - sx, out[0][1] - sy), 3.0) << out[0][0] << ", " << out[0][1];
}

// A plateau (equal top-hat values side by side: a vertical, horizontal or diagonal pair, a
// square) is one candidate, at its first pixel in row-major order, wherever it lies: in the
// first row or column, in the middle of a row (where the peaks are tested 16 pixels at a time)
// or at the last column.
TEST(SpotProposer, EveryPlateauIsOneCandidate) {
  auto img = uniformImage(640, 480, 0, 0, 0);
  // One half-resolution pixel: a 2x2 full-resolution block on even pixels.
  const auto block = [&](int hx, int hy) {
    fillRect(img, 2 * hx, 2 * hy, 2 * hx + 1, 2 * hy + 1, 200, 200, 200);
  };
  const std::vector<std::vector<std::array<int, 2>>> shapes = {
      {{0, 0}, {0, 1}},                  // vertical pair
      {{0, 0}, {1, 0}},                  // horizontal pair
      {{0, 0}, {1, 1}},                  // diagonal, down to the right
      {{1, 0}, {0, 1}},                  // diagonal, down to the left
      {{0, 0}, {1, 0}, {0, 1}, {1, 1}},  // square
  };
  const std::array<int, 8> xs = {0, 16, 31, 47, 100, 160, 250, 318};
  const std::array<int, 5> ys = {0, 40, 90, 150, 238};
  int placed = 0;
  for (std::size_t t = 0; t < shapes.size(); ++t) {
    for (const int x : xs) {
      const int y = ys[t];
      for (const auto& d : shapes[t]) block(x + d[0], y + d[1]);
      ++placed;
    }
  }
  SpotProposer proposer(defaultProposalRankerModel(), {});
  std::vector<std::array<int, 2>> out;
  proposer.propose(img, 64, out);
  EXPECT_EQ(proposer.lastCandidateCount(), placed);
}

// Odd sizes: the half-resolution maps are area averages over a little more than 2x2, and the
// last full-resolution column and row stay out of the 2x2 block counts.
TEST(SpotProposer, OddSizedImagesFindTheSpotAndTinyOnesDoNotFail) {
  auto img = uniformImage(641, 481, 70, 85, 100);
  addNoise(img, 4, 7);
  drawLaserSpot(img, 640.0, 240.0);  // on the last column
  drawLaserSpot(img, 101.0, 61.0);
  SpotProposer proposer(defaultProposalRankerModel(), {});
  std::vector<std::array<int, 2>> out;
  proposer.propose(img, 8, out);
  ASSERT_GE(out.size(), 2u);
  const auto near = [&](double x, double y) {
    return std::any_of(out.begin(), out.begin() + 2,
                       [&](const auto& q) { return std::hypot(q[0] - x, q[1] - y) <= 3.0; });
  };
  EXPECT_TRUE(near(101.0, 61.0));
  EXPECT_TRUE(near(639.0, 240.0));  // the nearest half-resolution centre 2 x + 1
  for (const auto& size : {std::array<int, 2>{3, 3}, {2, 5}, {5, 2}, {9, 7}}) {
    auto tiny = uniformImage(size[0], size[1], 40, 40, 40);
    tiny.bgr[2] = 255;  // one red pixel
    proposer.propose(tiny, 8, out);
    for (const auto& q : out) {
      EXPECT_LT(q[0], size[0]);
      EXPECT_LT(q[1], size[1]);
    }
  }
}

TEST(SpotProposer, ProposalsAreCountedSeparatedAndOnHalfResolutionCentres) {
  auto img = uniformImage(320, 240, 120, 120, 120);
  addNoise(img, 40, 3);  // peaks everywhere
  for (const int radius : {0, 3, 5}) {
    SpotProposer proposer(defaultProposalRankerModel(), {.suppress_radius_px = radius});
    std::vector<std::array<int, 2>> out;
    proposer.propose(img, 20, out);
    ASSERT_EQ(out.size(), 20u);
    for (std::size_t i = 0; i < out.size(); ++i) {
      EXPECT_EQ(out[i][0] % 2, 1);
      EXPECT_EQ(out[i][1] % 2, 1);
      EXPECT_LT(out[i][0], 320);
      EXPECT_LT(out[i][1], 240);
      for (std::size_t j = 0; j < i; ++j) {
        const int d = std::max(std::abs(out[i][0] - out[j][0]), std::abs(out[i][1] - out[j][1]));
        EXPECT_GT(d, 2 * radius) << i << " vs " << j;
      }
    }
    std::vector<std::array<int, 2>> again;
    proposer.propose(img, 20, again);
    EXPECT_EQ(again, out);
  }
}

// A disc of radius r [px] at (cx, cy), every channel at 255 (a clipped core).
void clippedDisc(drivers::ColorImage& img, double cx, double cy, double r) {
  for (int y = 0; y < img.height; ++y) {
    for (int x = 0; x < img.width; ++x) {
      if (std::hypot(x - cx, y - cy) > r) continue;
      std::uint8_t* p = &img.bgr[(static_cast<std::size_t>(y) * img.width + x) * 3];
      p[0] = p[1] = p[2] = 255;
    }
  }
}

// Paper just below clipping in bright light: red at the white level, green and blue below it
// (a warm room), with noise; what a clipped core of a spot lies on.
drivers::ColorImage brightPaper() {
  auto img = uniformImage(640, 480, 236, 244, 252);
  addNoise(img, 3, 17);
  return img;
}

std::vector<std::array<int, 2>> coresOf(const drivers::ColorImage& img, int count = 8,
                                        const ClippedCoreParams& params = {}) {
  SpotProposer proposer(defaultProposalRankerModel(), {});
  std::vector<std::array<int, 2>> proposals, cores;
  proposer.propose(img, 8, proposals);
  proposer.clippedCores(params, count, cores);
  return cores;
}

TEST(ClippedCores, ACoreOnBrightPaperIsFoundAtItsCentre) {
  auto img = brightPaper();
  clippedDisc(img, 300.3, 200.7, 7.0);
  const auto cores = coresOf(img);
  ASSERT_EQ(cores.size(), 1u);
  EXPECT_LE(std::hypot(cores[0][0] - 300.3, cores[0][1] - 200.7), 1.0)
      << cores[0][0] << ", " << cores[0][1];
}

TEST(ClippedCores, DarkSurroundingsLargePatchesAndOutlinesAreNoCore) {
  // On a dark table the top-hats see a clipped disc; its ring is dark.
  auto dark = uniformImage(640, 480, 60, 70, 80);
  addNoise(dark, 3, 5);
  clippedDisc(dark, 300.0, 200.0, 7.0);
  EXPECT_TRUE(coresOf(dark).empty());
  // A clipped area larger than max_area_px (150 half-res pixels): paper or an object.
  auto large = brightPaper();
  clippedDisc(large, 300.0, 200.0, 16.0);
  EXPECT_TRUE(coresOf(large).empty());
  // A diagonal line fills too little of its bounding box.
  auto line = brightPaper();
  for (int i = 0; i < 60; ++i) fillRect(line, 200 + i, 100 + i, 201 + i, 101 + i, 255, 255, 255);
  EXPECT_TRUE(coresOf(line).empty());
  // Paper at the white level in one channel only (all of brightPaper's red) is no core, nor is
  // a patch of a pixel or two.
  auto speck = brightPaper();
  fillRect(speck, 100, 100, 101, 101, 255, 255, 255);
  EXPECT_TRUE(coresOf(speck).empty());
  // A frame that clips all over (the light switched on) is one patch, far too large.
  EXPECT_TRUE(coresOf(uniformImage(640, 480, 255, 255, 255)).empty());
}

TEST(ClippedCores, LargestFirstUpToTheCountAndOnlyAfterProposeFoundMaps) {
  auto img = brightPaper();
  clippedDisc(img, 100.0, 100.0, 4.0);
  clippedDisc(img, 400.0, 300.0, 8.0);
  clippedDisc(img, 500.0, 80.0, 6.0);
  auto cores = coresOf(img);
  ASSERT_EQ(cores.size(), 3u);
  EXPECT_LE(std::hypot(cores[0][0] - 400.0, cores[0][1] - 300.0), 1.0);
  EXPECT_LE(std::hypot(cores[1][0] - 500.0, cores[1][1] - 80.0), 1.0);
  EXPECT_LE(std::hypot(cores[2][0] - 100.0, cores[2][1] - 100.0), 1.0);
  const std::vector<std::array<int, 2>> first_two(cores.begin(), cores.begin() + 2);
  EXPECT_EQ(coresOf(img, 2), first_two);
  EXPECT_TRUE(coresOf(img, 0).empty());
  // Of equal patches the one whose first pixel comes first in row-major order goes first.
  auto twins = brightPaper();
  clippedDisc(twins, 500.0, 100.0, 5.0);
  clippedDisc(twins, 100.0, 101.0, 5.0);
  const auto both = coresOf(twins);
  ASSERT_EQ(both.size(), 2u);
  EXPECT_LE(std::hypot(both[0][0] - 500.0, both[0][1] - 100.0), 1.0);
  SpotProposer proposer(defaultProposalRankerModel(), {});
  std::vector<std::array<int, 2>> out{{1, 1}};
  proposer.clippedCores({}, 8, out);  // no propose() yet
  EXPECT_TRUE(out.empty());
  std::vector<std::array<int, 2>> proposals;
  proposer.propose(img, 8, proposals);
  proposer.clippedCores({}, 8, out);
  EXPECT_EQ(out, cores);
  proposer.propose(img, 0, proposals);  // no maps
  proposer.clippedCores({}, 8, out);
  EXPECT_TRUE(out.empty());
}

TEST(ClippedCores, InvalidParametersThrowWithTheValues) {
  SpotProposer proposer(defaultProposalRankerModel(), {});
  std::vector<std::array<int, 2>> out;
  const std::string rule =
      "clipped cores: min_level and ring_level must be in 0..255, 1 <= min_area_px <= "
      "max_area_px, min_fill and min_ring_share in 0..1; got ";
  EXPECT_EQ(test_support::errorOf([&] { proposer.clippedCores({.min_level = 256}, 1, out); }),
            rule + "256, 225, 3, 150, 0.350000, 0.900000");
  EXPECT_EQ(test_support::errorOf([&] { proposer.clippedCores({.min_area_px = 0}, 1, out); }),
            rule + "253, 225, 0, 150, 0.350000, 0.900000");
  EXPECT_EQ(test_support::errorOf([&] { proposer.clippedCores({.min_fill = 1.5}, 1, out); }),
            rule + "253, 225, 3, 150, 1.500000, 0.900000");
  EXPECT_EQ(
      test_support::errorOf([&] { proposer.clippedCores({.min_ring_share = -0.1}, 1, out); }),
      rule + "253, 225, 3, 150, 0.350000, -0.100000");
}

// The run labelling against OpenCV's labelling: random patches of every shape, size and place
// (at the map's edges too), on surroundings of random brightness. Each half-resolution pixel
// is a uniform 2x2 block, so the maps' 2x2 averages are the block values exactly.
TEST(ClippedCores, TheRunLabellingFindsWhatOpenCvsLabellingFinds) {
  std::mt19937 rng(4242);
  const int w = 160, h = 120;  // half resolution
  int compared = 0, patches = 0;
  for (int round = 0; round < 40; ++round) {
    SCOPED_TRACE(round);
    cv::Mat low(h, w, CV_8U);  // min(B, G, R) of each half-res pixel
    std::uniform_int_distribution<int> bg(round % 2 == 0 ? 215 : 150, 252);
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) low.at<std::uint8_t>(y, x) = static_cast<std::uint8_t>(bg(rng));
    }
    std::uniform_int_distribution<int> px(-3, w + 2), py(-3, h + 2), size(0, 9), level(253, 255);
    for (int k = 0; k < 25; ++k) {
      const int x0 = px(rng), y0 = py(rng), sx = size(rng), sy = size(rng);
      for (int y = y0; y <= y0 + sy; ++y) {
        for (int x = x0; x <= x0 + sx; ++x) {
          if (x < 0 || y < 0 || x >= w || y >= h) continue;
          if (rng() % 4 == 0) continue;  // ragged patches
          low.at<std::uint8_t>(y, x) = static_cast<std::uint8_t>(level(rng));
        }
      }
    }
    drivers::ColorImage img = uniformImage(2 * w, 2 * h, 0, 0, 0);
    for (int y = 0; y < 2 * h; ++y) {
      for (int x = 0; x < 2 * w; ++x) {
        const std::uint8_t v = low.at<std::uint8_t>(y / 2, x / 2);
        std::uint8_t* p = &img.bgr[(static_cast<std::size_t>(y) * img.width + x) * 3];
        p[0] = v;  // the minimum in blue; green and red above it by a pixel-dependent amount
        p[1] = static_cast<std::uint8_t>(std::min(255, v + (x / 2 + y / 2) % 3));
        p[2] = static_cast<std::uint8_t>(std::min(255, v + 1));
      }
    }
    const ClippedCoreParams cp{.min_area_px = 2, .max_area_px = 60, .min_fill = 0.3,
                               .ring_level = 230, .min_ring_share = 0.7};
    // The definition, with OpenCV's labelling and a dilation of each patch.
    cv::Mat mask = low >= cp.min_level, labels, stats, centroids;
    const int n = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
    patches += n - 1;
    struct Ref {
      int area, label;
      std::array<int, 2> centre;
    };
    std::vector<Ref> ref;
    for (int i = 1; i < n; ++i) {
      const int area = stats.at<int>(i, cv::CC_STAT_AREA);
      const int bw = stats.at<int>(i, cv::CC_STAT_WIDTH), bh = stats.at<int>(i, cv::CC_STAT_HEIGHT);
      if (area < cp.min_area_px || area > cp.max_area_px || area < cp.min_fill * bw * bh) continue;
      cv::Mat patch = labels == i, grown;
      cv::dilate(patch, grown, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(5, 5)));
      const cv::Mat ring = grown & ~patch;
      const int ring_n = cv::countNonZero(ring);
      const int bright = cv::countNonZero(ring & (low >= cp.ring_level));
      if (ring_n == 0 || bright < cp.min_ring_share * ring_n) continue;
      ref.push_back({area, i,
                     {static_cast<int>(std::lround(2.0 * centroids.at<double>(i, 0) + 0.5)),
                      static_cast<int>(std::lround(2.0 * centroids.at<double>(i, 1) + 0.5))}});
    }
    std::sort(ref.begin(), ref.end(), [](const Ref& a, const Ref& b) {
      return a.area > b.area || (a.area == b.area && a.label < b.label);
    });
    std::vector<std::array<int, 2>> expected;
    for (const Ref& r : ref) expected.push_back(r.centre);
    EXPECT_EQ(coresOf(img, 1000, cp), expected);
    compared += static_cast<int>(expected.size());
  }
  // Most patches are rejected (too small, too large, ragged, dark around): all those rules
  // are compared too.
  EXPECT_GE(compared, 40);
  EXPECT_GE(patches, 10 * compared);
}

// Frames of the simulated camera (seed 24680, not a training seed): nearly every visible spot
// has a proposal within 6 px (the crop network's reach) among the best 8.
TEST(SpotProposer, RenderedSpotsAreAmongTheBestEightProposals) {
  using namespace laserbt::drivers::sim;
  CameraRenderer renderer{CameraParams{}};
  std::mt19937_64 rng(24680);
  SpotProposer proposer(defaultProposalRankerModel(), {});
  std::vector<std::array<int, 2>> out;
  int visible = 0, covered = 0;
  for (int i = 0; i < 12; ++i) {
    const DatasetKind kind = i < 6 ? DatasetKind::kEasy : DatasetKind::kHard;
    const RenderedFrame f = renderConditions(sampleConditions(kind, 0.0, rng), renderer, rng);
    if (!f.spot.visible) continue;
    ++visible;
    proposer.propose(f.frame.color, 8, out);
    for (const auto& c : out) {
      if (std::hypot(c[0] - f.spot.x, c[1] - f.spot.y) <= 6.0) {
        ++covered;
        break;
      }
    }
  }
  ASSERT_GE(visible, 10);
  EXPECT_GE(covered, visible - 1);
}

}  // namespace
}  // namespace laserbt::perception
