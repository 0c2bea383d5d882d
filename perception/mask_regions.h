#pragma once
// Internal to perception: the 8-connected regions of a binary map, labelled by runs. Each row's
// runs of set pixels are joined (union-find) to the runs of the row above that touch them
// (overlapping or meeting at a corner), so the work goes with the number of runs, not of
// pixels: a map set all over costs about as little as an empty one. Used for the classical
// detector's saturated regions and the proposer's clipped cores.

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <vector>

namespace laserbt::perception {

/// The first index in [x, width) whose byte in `row` is non-zero, or `width`. Zero bytes are
/// skipped 8 at a time, since most of a sparse map is zero.
inline int nextNonZero(const std::uint8_t* row, int x, int width) {
  for (; x + 8 <= width; x += 8) {
    std::uint64_t word;
    std::memcpy(&word, row + x, 8);
    if (word != 0) break;
  }
  while (x < width && row[x] == 0) ++x;
  return x;
}

struct MaskRegion {
  int area = 0;                        ///< pixels
  long sum_x = 0, sum_y = 0;           ///< sums of the pixels' x and of their y
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;  ///< bounding box, inclusive
  /// Where a scan of the 2x2 blocks (block rows top down, blocks left to right, in a block its
  /// pixels (0,0) (1,0) (0,1) (1,1)) first meets the region: the order in which a flood fill
  /// started block by block, as OpenCV's block-based labelling numbers them, finds regions.
  long block_order = 0;
};

class MaskRegions {
 public:
  /// Labels the non-zero bytes of `mask`, `width` x `height` with rows `stride` bytes apart.
  /// regions() are then in row-major order of their first pixel.
  void label(const std::uint8_t* mask, int width, int height, std::size_t stride);
  const std::vector<MaskRegion>& regions() const { return regions_; }
  /// The pixels of regions()[i] as row-major indices y * width + x, in row-major order.
  void pixels(std::size_t i, std::vector<int>& out) const;

 private:
  struct Run {
    int y = 0, x0 = 0, x1 = 0;  // x1 inclusive
  };
  int rootOf(int r);

  int width_ = 0;
  std::vector<Run> runs_;
  std::vector<int> parent_;       // union-find over runs; a root is its region's lowest run
  std::vector<int> next_;         // from a root, its region's runs in order
  std::vector<int> region_root_;  // per region
  std::vector<int> region_of_;    // per root run, its region
  std::vector<MaskRegion> regions_;
};

}  // namespace laserbt::perception
