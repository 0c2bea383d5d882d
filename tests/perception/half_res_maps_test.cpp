#include "perception/half_res_maps.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <random>
#include <string>
#include <vector>

namespace laserbt::perception {
namespace {

drivers::ColorImage imageOf(int width, int height, const std::vector<std::uint8_t>& bgr) {
  drivers::ColorImage image;
  image.width = width;
  image.height = height;
  image.bgr = bgr;
  return image;
}

// Channel values drawn from `levels` (the thresholds of the block measures and their
// neighbours), or uniformly when `levels` is empty.
drivers::ColorImage randomImage(int width, int height, std::uint32_t seed,
                                const std::vector<std::uint8_t>& levels = {}) {
  std::mt19937 rng(seed);
  std::vector<std::uint8_t> bgr(static_cast<std::size_t>(width) * height * 3);
  for (std::uint8_t& v : bgr) {
    v = levels.empty() ? static_cast<std::uint8_t>(rng() % 256) : levels[rng() % levels.size()];
  }
  return imageOf(width, height, bgr);
}

void expectSameMaps(const drivers::ColorImage& image, const std::string& what) {
  HalfResMaps fast, reference;
  halfResMaps(image, fast);
  halfResMapsReference(image, reference);
  ASSERT_EQ(fast.width, image.width / 2) << what;
  ASSERT_EQ(fast.height, image.height / 2) << what;
  EXPECT_EQ(fast.width, reference.width) << what;
  EXPECT_EQ(fast.height, reference.height) << what;
  EXPECT_EQ(fast.b, reference.b) << what;
  EXPECT_EQ(fast.g, reference.g) << what;
  EXPECT_EQ(fast.r, reference.r) << what;
  EXPECT_EQ(fast.chroma, reference.chroma) << what;
  EXPECT_EQ(fast.clip, reference.clip) << what;
  EXPECT_EQ(fast.saturated, reference.saturated) << what;
}

TEST(HalfResMaps, OneBlockByHand) {
  // Four pixels (B, G, R): a red-clipped one, a white one, a dark red one, a grey one.
  const drivers::ColorImage image =
      imageOf(2, 2,
              {10, 20, 250,   /* clipped: R 250, min(G, B) 10 */
               250, 246, 255, /* saturated: all >= 245; R - min 9 but R - max 5 */
               0, 30, 100,    /* red excess 70 */
               200, 200, 200});
  for (const bool fast : {true, false}) {
    HalfResMaps maps;
    fast ? halfResMaps(image, maps) : halfResMapsReference(image, maps);
    ASSERT_EQ(maps.width, 1);
    ASSERT_EQ(maps.height, 1);
    EXPECT_EQ(maps.b[0], (10 + 250 + 0 + 200 + 2) / 4);
    EXPECT_EQ(maps.g[0], (20 + 246 + 30 + 200 + 2) / 4);
    EXPECT_EQ(maps.r[0], (250 + 255 + 100 + 200 + 2) / 4);
    EXPECT_EQ(maps.chroma[0], 250 - 20);
    EXPECT_EQ(maps.clip[0], 1);  // the first pixel; the second has R 255 and min 246 (9 >= 6)
    EXPECT_EQ(maps.saturated[0], 1);
  }
}

TEST(HalfResMaps, ThresholdsAreInclusiveAndExclusiveAsDefined) {
  // One block per case: (B, G, R) of its four pixels all alike.
  struct Case {
    std::uint8_t b, g, r;
    int clip, saturated, chroma;
  };
  const std::vector<Case> cases = {
      {242, 242, 248, 1, 0, 6},  // R 248, R - min(G, B) 6: clipped
      {243, 243, 248, 0, 0, 5},  // R - min 5: not clipped
      {0, 0, 247, 0, 0, 247},    // R 247: not clipped
      {245, 245, 245, 0, 4, 0},  // all 245: saturated (4 pixels)
      {244, 255, 255, 1, 0, 0},  // B 244: not saturated, but clipped (R 255, min 244)
      {255, 0, 10, 0, 0, 0},     // red excess negative: 0
  };
  std::vector<std::uint8_t> bgr;
  const int width = 2 * static_cast<int>(cases.size());
  bgr.resize(static_cast<std::size_t>(width) * 2 * 3);
  for (int y = 0; y < 2; ++y) {
    for (int x = 0; x < width; ++x) {
      const Case& c = cases[static_cast<std::size_t>(x / 2)];
      std::uint8_t* p = bgr.data() + (static_cast<std::size_t>(y) * width + x) * 3;
      p[0] = c.b;
      p[1] = c.g;
      p[2] = c.r;
    }
  }
  HalfResMaps maps;
  halfResMaps(imageOf(width, 2, bgr), maps);
  for (std::size_t i = 0; i < cases.size(); ++i) {
    EXPECT_EQ(maps.clip[i], cases[i].clip) << "case " << i;
    EXPECT_EQ(maps.saturated[i], cases[i].saturated) << "case " << i;
    EXPECT_EQ(maps.chroma[i], cases[i].chroma) << "case " << i;
    EXPECT_EQ(maps.r[i], cases[i].r) << "case " << i;
  }
}

TEST(HalfResMaps, OnePassEqualsTheReferenceOnCameraSizedImages) {
  expectSameMaps(randomImage(640, 480, 1), "uniform 640x480");
  const std::vector<std::uint8_t> levels = {0,   5,   6,   7,   10,  100, 200, 239, 240, 241, 242,
                                            243, 244, 245, 246, 247, 248, 249, 250, 253, 254, 255};
  for (std::uint32_t seed = 2; seed < 6; ++seed) {
    expectSameMaps(randomImage(640, 480, seed, levels),
                   "levels 640x480 seed " + std::to_string(seed));
  }
}

TEST(HalfResMaps, OnePassEqualsTheReferenceAtEveryWidthOfTheTail) {
  // Half widths 1 .. 40 cover every remainder of the 16-block vector loop and none.
  for (int half_width = 1; half_width <= 40; ++half_width) {
    expectSameMaps(randomImage(2 * half_width, 6, static_cast<std::uint32_t>(100 + half_width)),
                   "width " + std::to_string(2 * half_width));
  }
}

TEST(HalfResMaps, OddSizesDropTheLastRowAndColumnFromTheBlocks) {
  const drivers::ColorImage odd = randomImage(641, 481, 7);
  HalfResMaps maps;
  halfResMaps(odd, maps);
  EXPECT_EQ(maps.width, 320);
  EXPECT_EQ(maps.height, 240);
  expectSameMaps(odd, "641x481");
  // The block measures of the odd image are those of its even 640x480 part.
  std::vector<std::uint8_t> even_bgr;
  for (int y = 0; y < 480; ++y) {
    const auto row = odd.bgr.begin() + static_cast<std::ptrdiff_t>(y) * 641 * 3;
    even_bgr.insert(even_bgr.end(), row, row + 640 * 3);
  }
  HalfResMaps even;
  halfResMaps(imageOf(640, 480, even_bgr), even);
  EXPECT_EQ(maps.chroma, even.chroma);
  EXPECT_EQ(maps.clip, even.clip);
  EXPECT_EQ(maps.saturated, even.saturated);
}

TEST(ClassicalSeedRow, OnePixelByHand) {
  // (B, G, R): a red-clipped pixel, a white one, a pale one.
  const std::vector<std::uint8_t> bgr = {10, 20, 250, 246, 250, 255, 200, 190, 100};
  std::uint8_t light[3], chroma[3], red[3], sat[3];
  classicalSeedRow(bgr.data(), 3, 80, light, chroma, red, sat);
  EXPECT_EQ(light[0], (2 * 250 + 10) / 3);
  EXPECT_EQ(chroma[0], 250 - 20);
  EXPECT_EQ(red[0], 80);
  EXPECT_EQ(sat[0], 0);
  EXPECT_EQ(light[1], (2 * 255 + 246) / 3);
  EXPECT_EQ(chroma[1], 5);
  EXPECT_EQ(red[1], 80);  // R 255, min(G, B) 246: 9 below
  EXPECT_EQ(sat[1], 255);
  EXPECT_EQ(light[2], (2 * 100 + 190) / 3);
  EXPECT_EQ(chroma[2], 0);
  EXPECT_EQ(red[2], 0);
  EXPECT_EQ(sat[2], 0);
}

TEST(ClassicalSeedRow, VectorisedEqualsThePlainDefinitionAtEveryWidthAndLevel) {
  const std::vector<std::uint8_t> levels = {0,   1,   2,   5,   6,   7,   100, 127, 128,
                                            200, 241, 242, 243, 244, 245, 246, 247, 248,
                                            249, 250, 251, 252, 253, 254, 255};
  for (int width = 1; width <= 70; ++width) {
    for (const bool uniform : {true, false}) {
      const drivers::ColorImage row =
          randomImage(width, 1, static_cast<std::uint32_t>(width * 2 + (uniform ? 0 : 1)),
                      uniform ? std::vector<std::uint8_t>{} : levels);
      std::vector<std::uint8_t> a(4 * static_cast<std::size_t>(width)), b(a.size());
      const auto w = static_cast<std::size_t>(width);
      classicalSeedRow(row.bgr.data(), width, 80, a.data(), a.data() + w, a.data() + 2 * w,
                       a.data() + 3 * w);
      classicalSeedRowReference(row.bgr.data(), width, 80, b.data(), b.data() + w, b.data() + 2 * w,
                                b.data() + 3 * w);
      EXPECT_EQ(a, b) << "width " << width << (uniform ? ", uniform" : ", levels");
    }
  }
  // Every value of (2 R + min(G, B)) / 3: R and min(G, B) over all 256 x 256 pairs.
  std::vector<std::uint8_t> bgr;
  for (int r = 0; r < 256; ++r) {
    for (int m = 0; m < 256; ++m) {
      bgr.insert(bgr.end(), {static_cast<std::uint8_t>(m), 255, static_cast<std::uint8_t>(r)});
    }
  }
  const int n = 256 * 256;
  std::vector<std::uint8_t> a(4 * static_cast<std::size_t>(n)), b(a.size());
  classicalSeedRow(bgr.data(), n, 80, a.data(), a.data() + n, a.data() + 2 * n, a.data() + 3 * n);
  classicalSeedRowReference(bgr.data(), n, 80, b.data(), b.data() + n, b.data() + 2 * n,
                            b.data() + 3 * n);
  EXPECT_EQ(a, b);
}

}  // namespace
}  // namespace laserbt::perception
