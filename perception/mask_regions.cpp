#include "perception/mask_regions.h"

#include <algorithm>
#include <cstring>

namespace laserbt::perception {

int MaskRegions::rootOf(int r) {
  while (parent_[static_cast<std::size_t>(r)] != r) {
    int& up = parent_[static_cast<std::size_t>(r)];
    up = parent_[static_cast<std::size_t>(up)];  // path halving
    r = up;
  }
  return r;
}

void MaskRegions::label(const std::uint8_t* mask, int width, int height, std::size_t stride) {
  width_ = width;
  runs_.clear();
  parent_.clear();
  regions_.clear();
  region_root_.clear();
  std::size_t above = 0, above_end = 0;  // the runs of the row above
  for (int y = 0; y < height; ++y) {
    const std::uint8_t* row = mask + static_cast<std::size_t>(y) * stride;
    const std::size_t first = runs_.size();
    for (int x = nextNonZero(row, 0, width); x < width; x = nextNonZero(row, x, width)) {
      const int x0 = x;
      while (x < width && row[x]) ++x;
      runs_.push_back({y, x0, x - 1});
      parent_.push_back(static_cast<int>(runs_.size()) - 1);
    }
    // Join to the runs above that touch; the runs of both rows are in x order.
    std::size_t a = above;
    for (std::size_t k = first; k < runs_.size(); ++k) {
      const Run& r = runs_[k];
      while (a < above_end && runs_[a].x1 < r.x0 - 1) ++a;
      for (std::size_t b = a; b < above_end && runs_[b].x0 <= r.x1 + 1; ++b) {
        const int ra = rootOf(static_cast<int>(b)), rb = rootOf(static_cast<int>(k));
        if (ra != rb) parent_[static_cast<std::size_t>(std::max(ra, rb))] = std::min(ra, rb);
      }
    }
    above = first;
    above_end = runs_.size();
  }
  // Unions keep the lower run as the root, so the roots, in run order, are the regions in
  // row-major order of their first pixels.
  const std::size_t n = runs_.size();
  next_.assign(n, -1);
  region_of_.assign(n, -1);
  for (std::size_t k = 0; k < n; ++k) {
    if (rootOf(static_cast<int>(k)) != static_cast<int>(k)) continue;
    region_of_[k] = static_cast<int>(regions_.size());
    region_root_.push_back(static_cast<int>(k));
    regions_.emplace_back();
  }
  const long blocks_per_row = (width + 1) / 2;
  for (std::size_t k = n; k-- > 0;) {  // backwards, so each region's list is in run order
    const int root = rootOf(static_cast<int>(k));
    const Run& r = runs_[k];
    MaskRegion& m = regions_[static_cast<std::size_t>(region_of_[static_cast<std::size_t>(root)])];
    const int len = r.x1 - r.x0 + 1;
    // A run's first pixel comes first in the block scan among its pixels: later pixels are in
    // the same block row and in its block or later ones.
    const long block = ((r.y / 2) * blocks_per_row + r.x0 / 2) * 4 + (r.y % 2) * 2 + r.x0 % 2;
    if (m.area == 0) {
      m.x0 = r.x0, m.x1 = r.x1, m.y0 = m.y1 = r.y;
      m.block_order = block;
    }
    m.area += len;
    m.x0 = std::min(m.x0, r.x0), m.x1 = std::max(m.x1, r.x1);
    m.y0 = std::min(m.y0, r.y), m.y1 = std::max(m.y1, r.y);
    m.sum_x += static_cast<long>(r.x0 + r.x1) * len / 2;  // len (x0 + x1) is even
    m.sum_y += static_cast<long>(r.y) * len;
    m.block_order = std::min(m.block_order, block);
    if (static_cast<int>(k) != root) {
      next_[k] = next_[static_cast<std::size_t>(root)];
      next_[static_cast<std::size_t>(root)] = static_cast<int>(k);
    }
  }
}

void MaskRegions::pixels(std::size_t i, std::vector<int>& out) const {
  out.clear();
  for (int r = region_root_[i]; r >= 0; r = next_[static_cast<std::size_t>(r)]) {
    const Run& run = runs_[static_cast<std::size_t>(r)];
    for (int x = run.x0; x <= run.x1; ++x) out.push_back(run.y * width_ + x);
  }
}

}  // namespace laserbt::perception
