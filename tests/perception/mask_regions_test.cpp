#include "perception/mask_regions.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <random>
#include <vector>

namespace laserbt::perception {
namespace {

// Random maps of every kind (sparse specks, ragged blobs, a map set nearly all over; odd and
// even sizes) against OpenCV's labelling: the same regions with the same area, sums and box,
// in row-major order of their first pixel; and block_order orders them as a scan of 2x2
// blocks meets them.
TEST(MaskRegions, RegionsAreOpenCvsInTheirOrders) {
  std::mt19937 rng(777);
  MaskRegions labeller;
  std::vector<int> pixels;
  int regions_seen = 0;
  for (int round = 0; round < 30; ++round) {
    SCOPED_TRACE(round);
    const int w = 40 + round % 7, h = 30 + round % 5;
    const double share = round % 3 == 0 ? 0.05 : round % 3 == 1 ? 0.35 : 0.9;
    cv::Mat mask(h, w, CV_8U);
    std::bernoulli_distribution on(share);
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) mask.at<std::uint8_t>(y, x) = on(rng) ? 255 : 0;
    }
    labeller.label(mask.ptr<std::uint8_t>(0), w, h, mask.step[0]);
    cv::Mat labels, stats, centroids;
    const int n = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
    const std::vector<MaskRegion>& regions = labeller.regions();
    ASSERT_EQ(static_cast<int>(regions.size()), n - 1);
    // Row-major order of first pixels, and each region's label in OpenCV's numbering.
    std::vector<int> label_of;
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        const int l = labels.at<int>(y, x);
        if (l > 0 && std::find(label_of.begin(), label_of.end(), l) == label_of.end()) {
          label_of.push_back(l);
        }
      }
    }
    for (std::size_t i = 0; i < regions.size(); ++i) {
      const MaskRegion& r = regions[i];
      const int l = label_of[i];
      EXPECT_EQ(r.area, stats.at<int>(l, cv::CC_STAT_AREA));
      EXPECT_EQ(r.x0, stats.at<int>(l, cv::CC_STAT_LEFT));
      EXPECT_EQ(r.y0, stats.at<int>(l, cv::CC_STAT_TOP));
      EXPECT_EQ(r.x1 - r.x0 + 1, stats.at<int>(l, cv::CC_STAT_WIDTH));
      EXPECT_EQ(r.y1 - r.y0 + 1, stats.at<int>(l, cv::CC_STAT_HEIGHT));
      EXPECT_NEAR(static_cast<double>(r.sum_x) / r.area, centroids.at<double>(l, 0), 1e-9);
      EXPECT_NEAR(static_cast<double>(r.sum_y) / r.area, centroids.at<double>(l, 1), 1e-9);
      labeller.pixels(i, pixels);
      ASSERT_EQ(static_cast<int>(pixels.size()), r.area);
      EXPECT_TRUE(std::is_sorted(pixels.begin(), pixels.end()));
      for (const int p : pixels) EXPECT_EQ(labels.at<int>(p / w, p % w), l);
    }
    // The 2x2-block scan: blocks row by row, in a block (0,0) (1,0) (0,1) (1,1).
    std::vector<int> block_scan;
    for (int by = 0; by < h; by += 2) {
      for (int bx = 0; bx < w; bx += 2) {
        for (const auto& [dx, dy] : {std::pair{0, 0}, {1, 0}, {0, 1}, {1, 1}}) {
          if (bx + dx >= w || by + dy >= h) continue;
          const int l = labels.at<int>(by + dy, bx + dx);
          if (l > 0 && std::find(block_scan.begin(), block_scan.end(), l) == block_scan.end()) {
            block_scan.push_back(l);
          }
        }
      }
    }
    std::vector<std::size_t> by_block(regions.size());
    for (std::size_t i = 0; i < by_block.size(); ++i) by_block[i] = i;
    std::sort(by_block.begin(), by_block.end(), [&](std::size_t a, std::size_t b) {
      return regions[a].block_order < regions[b].block_order;
    });
    for (std::size_t k = 0; k < by_block.size(); ++k) {
      EXPECT_EQ(label_of[by_block[k]], block_scan[k]) << k;
    }
    regions_seen += n - 1;
  }
  EXPECT_GE(regions_seen, 300);
}

TEST(MaskRegions, EmptyAndFullMaps) {
  MaskRegions labeller;
  std::vector<std::uint8_t> map(320 * 240, 0);
  labeller.label(map.data(), 320, 240, 320);
  EXPECT_TRUE(labeller.regions().empty());
  std::fill(map.begin(), map.end(), 1);
  labeller.label(map.data(), 320, 240, 320);
  ASSERT_EQ(labeller.regions().size(), 1u);
  EXPECT_EQ(labeller.regions()[0].area, 320 * 240);
  EXPECT_EQ(labeller.regions()[0].block_order, 0);
  // Rows further apart than the width (a view into a wider map).
  std::vector<std::uint8_t> wide(10 * 4, 0);
  wide[1 * 10 + 2] = wide[2 * 10 + 3] = 1;  // diagonal neighbours: one region
  wide[0 * 10 + 7] = 1;                     // beyond the width of 5: not read
  labeller.label(wide.data(), 5, 4, 10);
  ASSERT_EQ(labeller.regions().size(), 1u);
  EXPECT_EQ(labeller.regions()[0].area, 2);
}

}  // namespace
}  // namespace laserbt::perception
