#pragma once
// Half-resolution maps of the detectors, each computed vectorised and checked against a plain
// definition. The ranked spot proposals (perception/spot_proposals.h) are measured on maps from
// one colour image: each plane's 2x2 area average and three measures of the 2x2 block of
// full-resolution pixels. halfResMaps() computes them in one pass over the image
// for even sizes (the camera's); halfResMapsReference() with OpenCV's area resize and the
// block measures pixel by pixel, as tools/spot_proposals.py defines them. Both give the same
// bytes (tests/perception/half_res_maps_test.cpp).
// OpenCV stays inside the .cpp.

#include <cstdint>
#include <vector>

#include "drivers/types.h"

namespace laserbt::perception {

/// Row-major maps of width x height = image width / 2 x image height / 2 (rounded down).
struct HalfResMaps {
  int width = 0;
  int height = 0;
  /// The 2x2 area average of each plane, (sum + 2) / 4 rounded down, as cv::resize INTER_AREA
  /// gives for an even size (odd sizes: INTER_AREA's own weights over the whole image).
  std::vector<std::uint8_t> b, g, r;
  /// The largest red excess R - max(G, B) (0 when negative) of the block's four pixels.
  std::vector<std::uint8_t> chroma;
  /// 1 when a pixel of the block is red-clipped (R >= 248 and min(G, B) <= R - 6), else 0.
  std::vector<std::uint8_t> clip;
  /// How many pixels of the block have R, G and B >= 245 (0..4).
  std::vector<std::uint8_t> saturated;
};

/// The maps of `image` (well formed, at least 2x2); `out` keeps its buffers between calls.
void halfResMaps(const drivers::ColorImage& image, HalfResMaps& out);

/// The same, plainly (the definition the fast pass is checked against, and its path for odd
/// sizes).
void halfResMapsReference(const drivers::ColorImage& image, HalfResMaps& out);

/// The classical detector's seed maps (perception/DETECTOR.md, "Method") of one row of `width`
/// half-resolution BGR pixels: light = (2 R + min(G, B)) / 3 rounded down; chroma = R - max(G, B),
/// 0 when negative; red_saturated = `bonus` where R >= 248 and min(G, B) <= R - 6, else 0;
/// saturated = 255 where R, G and B are all >= 245, else 0. Each output holds `width` bytes.
void classicalSeedRow(const std::uint8_t* bgr, int width, std::uint8_t bonus, std::uint8_t* light,
                      std::uint8_t* chroma, std::uint8_t* red_saturated, std::uint8_t* saturated);

/// The same pixel by pixel (the definition classicalSeedRow() is checked against).
void classicalSeedRowReference(const std::uint8_t* bgr, int width, std::uint8_t bonus,
                               std::uint8_t* light, std::uint8_t* chroma,
                               std::uint8_t* red_saturated, std::uint8_t* saturated);

}  // namespace laserbt::perception
