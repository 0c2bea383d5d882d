#include "perception/spot_proposals.h"

#include "perception/half_res_maps.h"
#include "perception/mask_regions.h"

#include <opencv2/core.hpp>
#include <opencv2/core/hal/intrin.hpp>
#include <opencv2/imgproc.hpp>

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <numeric>
#include <stdexcept>
#include <string>
#include <utility>

namespace laserbt::perception {

// Feature order: keep identical to FEATURE_NAMES in tools/spot_proposals.py.
//  0-2  top-hats (half res, opening of background_window_px) of the red excess
//       c = R - max(G, B), of v = (2 R + min(G, B)) / 3, and the largest of B's, G's, R's own
//  3-5  the same three, largest within 5x5 half-res pixels
//  6-8  R, G, B of the half-res pixel
//  9    opening of v (v minus its top-hat), 10 opening of c
//  11   2x2 blocks with a red-clipped full-res pixel (R >= 248, min(G, B) <= R - 6), 5x5 sum
//  12   full-res pixels with R, G, B >= 245, in 5x5 half-res pixels; 13 the same in 9x9
//  14   largest full-resolution red excess in the 2x2 block
struct SpotProposer::Impl {
  ProposalRankerModel model;
  SpotProposalParams p;
  // Per feature, (log1p(value) - mean) / scale for every integer value a feature can take
  // (all features are integers: uint8 maps and counts up to 9 * 9 * 4).
  static constexpr int kMaxValue = 9 * 9 * 4;
  std::vector<float> table;  // kProposalFeatures x (kMaxValue + 1)
  HalfResMaps half;
  cv::Mat v, c, tmp, tc, tv, ta, dc, dv, da, bg_v, bg_c, clip2, sat2, chroma2, clip_sums, sat_sums,
      peaks, dilated, is_max, tall;
  std::vector<cv::Mat> channels;
  struct Candidate {
    int x = 0, y = 0;
    float score = 0.0f;
  };
  std::vector<Candidate> candidates;
  int last_count = 0;
  bool maps_valid = false;  // the maps are those of the last propose() call

  // Clipped cores (SpotProposer::clippedCores), the patches of core_mask labelled by runs
  // (mask_regions.h): a frame that clips all over (a light switched on) costs little more
  // than one that clips nowhere; a pixel-by-pixel flood fill took 1.4 ms on a white frame.
  struct Core {
    int area = 0, order = 0, x = 0, y = 0;  // order: row-major order of the first pixel
  };
  cv::Mat core_min, core_mask;
  MaskRegions core_regions;
  std::vector<int> core_pixels, ring_pixels;  // row-major half-res indices
  std::vector<std::uint8_t> in_core, in_ring;  // per half-res pixel, all 0 between patches
  std::vector<Core> cores;

  void findCores(const ClippedCoreParams& cp) {
    cores.clear();
    const int w = core_mask.cols, h = core_mask.rows;
    const auto pixels = static_cast<std::size_t>(w) * h;
    if (in_core.size() != pixels) in_core.assign(pixels, 0);  // both stay 0 between patches
    if (in_ring.size() != pixels) in_ring.assign(pixels, 0);
    core_regions.label(core_mask.ptr<std::uint8_t>(0), w, h, core_mask.step[0]);
    const std::vector<MaskRegion>& regions = core_regions.regions();
    for (std::size_t i = 0; i < regions.size(); ++i) {
      const MaskRegion& st = regions[i];
      const int bw = st.x1 - st.x0 + 1, bh = st.y1 - st.y0 + 1;
      if (st.area < cp.min_area_px || st.area > cp.max_area_px) continue;
      if (st.area < cp.min_fill * bw * bh) continue;
      core_regions.pixels(i, core_pixels);
      if (!brightRing(cp, w, h)) continue;
      // Half-res pixel x covers full-res 2 x and 2 x + 1: its centre is 2 x + 0.5.
      const double cx = static_cast<double>(st.sum_x) / st.area;
      const double cy = static_cast<double>(st.sum_y) / st.area;
      cores.push_back({st.area, static_cast<int>(i),
                       std::clamp(static_cast<int>(std::lround(2.0 * cx + 0.5)), 0, 2 * w - 1),
                       std::clamp(static_cast<int>(std::lround(2.0 * cy + 0.5)), 0, 2 * h - 1)});
    }
    std::sort(cores.begin(), cores.end(), [](const Core& a, const Core& b) {
      return a.area > b.area || (a.area == b.area && a.order < b.order);
    });
  }

  // The ring of the patch in core_pixels (the pixels up to 2 away, Chebyshev, outside it, in
  // the map) has min(B, G, R) >= ring_level in at least min_ring_share of its pixels.
  bool brightRing(const ClippedCoreParams& cp, int w, int h) {
    for (const int i : core_pixels) in_core[static_cast<std::size_t>(i)] = 1;
    ring_pixels.clear();
    for (const int i : core_pixels) {
      const int x = i % w, y = i / w;
      for (int ny = std::max(0, y - 2); ny <= std::min(h - 1, y + 2); ++ny) {
        for (int nx = std::max(0, x - 2); nx <= std::min(w - 1, x + 2); ++nx) {
          const auto k = static_cast<std::size_t>(ny * w + nx);
          if (in_core[k] || in_ring[k]) continue;
          in_ring[k] = 1;
          ring_pixels.push_back(static_cast<int>(k));
        }
      }
    }
    const std::uint8_t* low = core_min.ptr<std::uint8_t>(0);
    int bright = 0;
    for (const int k : ring_pixels) {
      bright += low[k] >= cp.ring_level ? 1 : 0;
      in_ring[static_cast<std::size_t>(k)] = 0;
    }
    for (const int i : core_pixels) in_core[static_cast<std::size_t>(i)] = 0;
    const auto ring = static_cast<double>(ring_pixels.size());
    return !ring_pixels.empty() && bright >= cp.min_ring_share * ring;
  }

  static constexpr int kMaxWidth = 256;  // widest layer accepted (a ranker is small)
  using RowMatrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  std::vector<RowMatrix> weights_t;  // per layer, inputs x outputs
  std::vector<Eigen::RowVectorXf> biases;
  RowMatrix z, hidden_a, hidden_b;

  void prepareLayers() {
    for (const ProposalRankerModel::Layer& l : model.layers) {
      weights_t.push_back(
          Eigen::Map<const RowMatrix>(l.weights.data(), l.outputs, l.inputs).transpose());
      biases.push_back(Eigen::Map<const Eigen::RowVectorXf>(l.bias.data(), l.outputs));
    }
  }

  // The MLP on all rows of z at once (one matrix product per layer).
  void scoreRows() {
    const RowMatrix* in = &z;
    for (std::size_t l = 0; l < weights_t.size(); ++l) {
      RowMatrix& out = l % 2 == 0 ? hidden_a : hidden_b;
      out.noalias() = *in * weights_t[l];
      out.rowwise() += biases[l];
      if (l + 1 < weights_t.size()) out = out.cwiseMax(0.0f);
      in = &out;
    }
    for (std::size_t i = 0; i < candidates.size(); ++i) {
      candidates[i].score = (*in)(static_cast<Eigen::Index>(i), 0);
    }
  }

  // Peak of `s`: >= min_peak, > the 4 neighbours before it in row-major order, >= the 4 after
  // (one pixel per plateau); marks 1 in `peaks`. Only pixels equal to their 3x3 maximum (a
  // vectorised dilation) and >= min_peak get the exact test, which inside the map runs on 16
  // pixels at a time (busy textures make many such pixels; tests/perception/
  // spot_proposals_test.cpp, EveryPlateauIsOneCandidate).
  void markPeaks(const cv::Mat& s) {
    cv::dilate(s, dilated, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(3, 3)));
    cv::compare(s, dilated, is_max, cv::CMP_GE);
    cv::compare(s, p.min_peak, tall, cv::CMP_GE);
    cv::bitwise_and(is_max, tall, is_max);
    const int rows = s.rows, cols = s.cols;
    for (int y = 0; y < rows; ++y) {
      const std::uint8_t* maybe = is_max.ptr<std::uint8_t>(y);
      const std::uint8_t* row = s.ptr<std::uint8_t>(y);
      const std::uint8_t* up = y > 0 ? s.ptr<std::uint8_t>(y - 1) : nullptr;
      std::uint8_t* mark = peaks.ptr<std::uint8_t>(y);
      // s >= all 8 neighbours where maybe is set; ties before it in row-major order lose the
      // plateau.
      const auto exact = [&](int x) {
        if (!maybe[x]) return;
        const int v0 = row[x];
        const bool left = x > 0, right = x + 1 < cols;
        if (left && row[x - 1] == v0) return;
        if (up && (up[x] == v0 || (left && up[x - 1] == v0) || (right && up[x + 1] == v0))) {
          return;
        }
        mark[x] = 1;
      };
      int x = 0;
#if CV_SIMD128
      // Inside columns of rows below the first, 16 at a time: the same test on vectors.
      if (up != nullptr && cols >= 18) {
        exact(0);
        const cv::v_uint8x16 one = cv::v_setall_u8(1);
        for (x = 1; x + 16 <= cols - 1; x += 16) {
          const cv::v_uint8x16 m = cv::v_load(maybe + x);
          if (!cv::v_check_any(m)) continue;
          const cv::v_uint8x16 v = cv::v_load(row + x);
          const cv::v_uint8x16 tie = (cv::v_load(row + x - 1) == v) | (cv::v_load(up + x) == v) |
                                     (cv::v_load(up + x - 1) == v) | (cv::v_load(up + x + 1) == v);
          const cv::v_uint8x16 keep = m & ~tie & one;
          cv::v_store(mark + x, cv::v_load(mark + x) | keep);
        }
      }
#endif
      for (x = nextNonZero(maybe, x, cols); x < cols; x = nextNonZero(maybe, x + 1, cols)) {
        exact(x);
      }
    }
  }

  // Reflect-101 border indices of the half-resolution maps for -kMaxRadius .. size - 1 +
  // kMaxRadius (cv::borderInterpolate's values, looked up instead of called per pixel).
  static constexpr int kMaxRadius = 4;
  std::vector<int> reflect_x, reflect_y;
  static void fillReflect(std::vector<int>& table, int size) {
    if (static_cast<int>(table.size()) == size + 2 * kMaxRadius) return;
    table.resize(static_cast<std::size_t>(size + 2 * kMaxRadius));
    for (int i = -kMaxRadius; i < size + kMaxRadius; ++i) {
      table[static_cast<std::size_t>(i + kMaxRadius)] =
          cv::borderInterpolate(i, size, cv::BORDER_REFLECT_101);
    }
  }

  // Sum of the uint8 map `src` over the (2 radius + 1)^2 window at (x, y), radius <=
  // kMaxRadius, with reflect-101 borders (what cv::boxFilter(..., normalize = false) in the
  // Python mirror gives). Inside the image from the integral image `sums`, near the border
  // pixel by pixel.
  int windowSum(const cv::Mat& src, const cv::Mat& sums, int x, int y, int radius) const {
    if (x - radius >= 0 && y - radius >= 0 && x + radius < src.cols && y + radius < src.rows) {
      const int x0 = x - radius, y0 = y - radius, x1 = x + radius + 1, y1 = y + radius + 1;
      return sums.ptr<int>(y1)[x1] - sums.ptr<int>(y0)[x1] - sums.ptr<int>(y1)[x0] +
             sums.ptr<int>(y0)[x0];
    }
    const int* rx = reflect_x.data() + kMaxRadius + x;
    const int* ry = reflect_y.data() + kMaxRadius + y;
    int sum = 0;
    for (int dy = -radius; dy <= radius; ++dy) {
      const std::uint8_t* row = src.ptr<std::uint8_t>(ry[dy]);
      for (int dx = -radius; dx <= radius; ++dx) sum += row[rx[dx]];
    }
    return sum;
  }

  void computeMaps(const drivers::ColorImage& image) {
    // The planes' 2x2 averages and the 2x2 block measures in one pass (half_res_maps.h).
    halfResMaps(image, half);
    const int w = half.width, h = half.height;
    const auto view = [&](std::vector<std::uint8_t>& m) { return cv::Mat(h, w, CV_8U, m.data()); };
    channels = {view(half.b), view(half.g), view(half.r)};
    clip2 = view(half.clip);
    sat2 = view(half.saturated);
    chroma2 = view(half.chroma);
    const cv::Mat& b = channels[0];
    const cv::Mat& g = channels[1];
    const cv::Mat& r = channels[2];
    cv::min(g, b, tmp);
    cv::addWeighted(r, 2.0 / 3.0, tmp, 1.0 / 3.0, 0.0, v);
    cv::max(g, b, tmp);
    cv::subtract(r, tmp, c);
    const cv::Mat k = cv::getStructuringElement(
        cv::MORPH_RECT, cv::Size(p.background_window_px, p.background_window_px));
    cv::morphologyEx(c, tc, cv::MORPH_TOPHAT, k);
    cv::morphologyEx(v, tv, cv::MORPH_TOPHAT, k);
    cv::morphologyEx(b, ta, cv::MORPH_TOPHAT, k);
    for (int i = 1; i < 3; ++i) {
      cv::morphologyEx(channels[static_cast<std::size_t>(i)], tmp, cv::MORPH_TOPHAT, k);
      cv::max(ta, tmp, ta);
    }
    const cv::Mat k5 = cv::getStructuringElement(cv::MORPH_RECT, cv::Size(5, 5));
    cv::dilate(tc, dc, k5);
    cv::dilate(tv, dv, k5);
    cv::dilate(ta, da, k5);
    cv::subtract(v, tv, bg_v);
    cv::subtract(c, tc, bg_c);
    fillReflect(reflect_x, w);
    fillReflect(reflect_y, h);
    cv::integral(clip2, clip_sums, CV_32S);
    cv::integral(sat2, sat_sums, CV_32S);
    peaks.create(h, w, CV_8U);
    peaks.setTo(0);
    markPeaks(tc);
    markPeaks(tv);
    markPeaks(ta);
  }

  void scoreCandidates() {
    candidates.clear();
    const int rows = peaks.rows, cols = peaks.cols;
    for (int y = 0; y < rows; ++y) {
      const std::uint8_t* mark = peaks.ptr<std::uint8_t>(y);
      for (int x = nextNonZero(mark, 0, cols); x < cols; x = nextNonZero(mark, x + 1, cols)) {
        candidates.push_back({x, y, 0.0f});
      }
    }
    z.resize(static_cast<Eigen::Index>(candidates.size()), kProposalFeatures);
    const auto u8 = [](const cv::Mat& m, int y, int x) {
      return static_cast<int>(m.ptr<std::uint8_t>(y)[x]);
    };
    for (std::size_t i = 0; i < candidates.size(); ++i) {
      const int x = candidates[i].x, y = candidates[i].y;
      const std::array<int, kProposalFeatures> f = {u8(tc, y, x),
                                                    u8(tv, y, x),
                                                    u8(ta, y, x),
                                                    u8(dc, y, x),
                                                    u8(dv, y, x),
                                                    u8(da, y, x),
                                                    u8(channels[2], y, x),
                                                    u8(channels[1], y, x),
                                                    u8(channels[0], y, x),
                                                    u8(bg_v, y, x),
                                                    u8(bg_c, y, x),
                                                    windowSum(clip2, clip_sums, x, y, 2),
                                                    windowSum(sat2, sat_sums, x, y, 2),
                                                    windowSum(sat2, sat_sums, x, y, 4),
                                                    u8(chroma2, y, x)};
      float* row = z.row(static_cast<Eigen::Index>(i)).data();
      for (int k = 0; k < kProposalFeatures; ++k) {
        const int value = std::clamp(f[static_cast<std::size_t>(k)], 0, kMaxValue);
        row[k] =
            table[static_cast<std::size_t>(k) * (kMaxValue + 1) + static_cast<std::size_t>(value)];
      }
    }
    if (!candidates.empty()) scoreRows();
  }
};

SpotProposer::SpotProposer(ProposalRankerModel model, const SpotProposalParams& params)
    : impl_(std::make_unique<Impl>()) {
  const auto bad = [](const std::string& what) {
    throw std::invalid_argument("spot proposals: " + what);
  };
  if (params.background_window_px < 3 || params.background_window_px % 2 == 0) {
    bad("background_window_px must be odd and >= 3, got " +
        std::to_string(params.background_window_px));
  }
  if (params.min_peak < 1 || params.suppress_radius_px < 0) {
    bad("min_peak must be >= 1 and suppress_radius_px >= 0");
  }
  if (model.mean.size() != kProposalFeatures || model.scale.size() != kProposalFeatures) {
    bad("ranker model needs " + std::to_string(kProposalFeatures) + " means and scales, got " +
        std::to_string(model.mean.size()) + " and " + std::to_string(model.scale.size()));
  }
  int inputs = kProposalFeatures;
  for (const ProposalRankerModel::Layer& l : model.layers) {
    if (l.inputs != inputs || l.outputs < 1 || l.outputs > Impl::kMaxWidth ||
        l.weights.size() != static_cast<std::size_t>(l.inputs) * l.outputs ||
        l.bias.size() != static_cast<std::size_t>(l.outputs)) {
      bad("ranker model layer shapes are inconsistent (a layer of " + std::to_string(l.inputs) +
          " -> " + std::to_string(l.outputs) + " after " + std::to_string(inputs) + " values)");
    }
    inputs = l.outputs;
  }
  if (model.layers.empty() || inputs != 1) bad("ranker model must end in one output");
  for (const float s : model.scale) {
    if (!(s > 0.0f)) bad("ranker model scales must be > 0");
  }
  impl_->model = std::move(model);
  impl_->p = params;
  impl_->prepareLayers();
  impl_->table.resize(static_cast<std::size_t>(kProposalFeatures) * (Impl::kMaxValue + 1));
  for (int i = 0; i < kProposalFeatures; ++i) {
    for (int v = 0; v <= Impl::kMaxValue; ++v) {
      impl_->table[static_cast<std::size_t>(i) * (Impl::kMaxValue + 1) +
                   static_cast<std::size_t>(v)] =
          (static_cast<float>(std::log1p(static_cast<double>(v))) -
           impl_->model.mean[static_cast<std::size_t>(i)]) /
          impl_->model.scale[static_cast<std::size_t>(i)];
    }
  }
}

SpotProposer::~SpotProposer() = default;

void checkClippedCoreParams(const ClippedCoreParams& params) {
  const auto level = [](int v) { return v >= 0 && v <= 255; };
  const auto share = [](double v) { return v >= 0.0 && v <= 1.0; };
  if (!level(params.min_level) || !level(params.ring_level) || params.min_area_px < 1 ||
      params.max_area_px < params.min_area_px || !share(params.min_fill) ||
      !share(params.min_ring_share)) {
    throw std::invalid_argument(
        "clipped cores: min_level and ring_level must be in 0..255, 1 <= min_area_px <= "
        "max_area_px, min_fill and min_ring_share in 0..1; got " +
        std::to_string(params.min_level) + ", " + std::to_string(params.ring_level) + ", " +
        std::to_string(params.min_area_px) + ", " + std::to_string(params.max_area_px) + ", " +
        std::to_string(params.min_fill) + ", " + std::to_string(params.min_ring_share));
  }
}

void SpotProposer::clippedCores(const ClippedCoreParams& params, int count,
                                std::vector<std::array<int, 2>>& out) {
  out.clear();
  checkClippedCoreParams(params);
  Impl& m = *impl_;
  if (count <= 0 || !m.maps_valid) return;
  cv::min(m.channels[0], m.channels[1], m.core_min);
  cv::min(m.core_min, m.channels[2], m.core_min);
  cv::compare(m.core_min, params.min_level, m.core_mask, cv::CMP_GE);
  if (cv::countNonZero(m.core_mask) < params.min_area_px) return;  // most frames
  m.findCores(params);
  for (const Impl::Core& c : m.cores) {
    if (static_cast<int>(out.size()) >= count) break;
    out.push_back({c.x, c.y});
  }
}

int SpotProposer::lastCandidateCount() const { return impl_->last_count; }

void SpotProposer::propose(const drivers::ColorImage& image, int count,
                           std::vector<std::array<int, 2>>& out) {
  out.clear();
  impl_->last_count = 0;
  impl_->maps_valid = false;
  if (count <= 0 || !image.wellFormed() || image.width < 2 || image.height < 2) return;
  impl_->computeMaps(image);
  impl_->maps_valid = true;
  impl_->scoreCandidates();
  auto& cands = impl_->candidates;
  impl_->last_count = static_cast<int>(cands.size());
  // Best score first, ties in row-major order (candidates are in row-major order). Only the
  // head is sorted; the rest only when suppression used the head up.
  const auto better = [&](const Impl::Candidate& a, const Impl::Candidate& b) {
    return a.score > b.score || (a.score == b.score && (a.y < b.y || (a.y == b.y && a.x < b.x)));
  };
  // r half-resolution pixels between proposals are 2 r between their centres 2x + 1.
  const int r = 2 * impl_->p.suppress_radius_px;
  std::size_t sorted = std::min(cands.size(), static_cast<std::size_t>(8 * count + 64));
  std::partial_sort(cands.begin(), cands.begin() + static_cast<std::ptrdiff_t>(sorted), cands.end(),
                    better);
  for (std::size_t i = 0; i < cands.size(); ++i) {
    if (i == sorted) {
      std::sort(cands.begin() + static_cast<std::ptrdiff_t>(sorted), cands.end(), better);
      sorted = cands.size();
    }
    const Impl::Candidate& cand = cands[i];
    const int cx = 2 * cand.x + 1, cy = 2 * cand.y + 1;
    const bool near = std::any_of(out.begin(), out.end(), [&](const std::array<int, 2>& t) {
      return std::abs(cx - t[0]) <= r && std::abs(cy - t[1]) <= r;
    });
    if (near) continue;
    out.push_back({cx, cy});
    if (static_cast<int>(out.size()) >= count) break;
  }
}

}  // namespace laserbt::perception
