#include "perception/half_res_maps.h"

#include <opencv2/core.hpp>
#include <opencv2/core/hal/intrin.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cstddef>

namespace laserbt::perception {
namespace {

void allocate(const drivers::ColorImage& image, HalfResMaps& out) {
  out.width = image.width / 2;
  out.height = image.height / 2;
  const std::size_t n = static_cast<std::size_t>(out.width) * out.height;
  for (std::vector<std::uint8_t>* m :
       {&out.b, &out.g, &out.r, &out.chroma, &out.clip, &out.saturated}) {
    m->resize(n);
  }
}

cv::Mat wrap(std::vector<std::uint8_t>& map, int width, int height) {
  return cv::Mat(height, width, CV_8U, map.data());
}

// The per-pixel measures of both detectors' maps: a pixel is red-clipped when R >= kClipLevel
// and min(G, B) <= R - kClipMargin, saturated when R, G and B are all >= kSaturatedLevel.
constexpr int kClipLevel = 248;
constexpr int kClipMargin = 6;
constexpr int kSaturatedLevel = 245;

struct PixelMeasures {
  int chroma;     // R - max(G, B), 0 when negative
  int clip;       // 0 / 1
  int saturated;  // 0 / 1
};

PixelMeasures measure(const std::uint8_t* bgr) {
  const int b = bgr[0], g = bgr[1], r = bgr[2];
  const int low = std::min(g, b);
  return {std::max(r - std::max(g, b), 0), r >= kClipLevel && r - low >= kClipMargin ? 1 : 0,
          std::min(low, r) >= kSaturatedLevel ? 1 : 0};
}

#if CV_SIMD128
// measure() of 16 pixels, as masks (0 or 255 per pixel) for clip and saturated.
struct PixelMeasures16 {
  cv::v_uint8x16 chroma, clip, saturated;
};

PixelMeasures16 measure16(const cv::v_uint8x16& b, const cv::v_uint8x16& g,
                          const cv::v_uint8x16& r) {
  const cv::v_uint8x16 low = cv::v_min(g, b);
  return {r - cv::v_max(g, b),  // saturating
          (r >= cv::v_setall_u8(kClipLevel)) & ((r - low) >= cv::v_setall_u8(kClipMargin)),
          cv::v_min(low, r) >= cv::v_setall_u8(kSaturatedLevel)};
}
#endif

}  // namespace

void halfResMapsReference(const drivers::ColorImage& image, HalfResMaps& out) {
  allocate(image, out);
  const int w = out.width, h = out.height;
  const cv::Mat bgr(image.height, image.width, CV_8UC3,
                    const_cast<std::uint8_t*>(image.bgr.data()));
  std::vector<cv::Mat> full;
  cv::split(bgr, full);
  cv::resize(full[0], wrap(out.b, w, h), cv::Size(w, h), 0, 0, cv::INTER_AREA);
  cv::resize(full[1], wrap(out.g, w, h), cv::Size(w, h), 0, 0, cv::INTER_AREA);
  cv::resize(full[2], wrap(out.r, w, h), cv::Size(w, h), 0, 0, cv::INTER_AREA);
  // The blocks pixel by pixel (an odd last row or column left out).
  const std::size_t stride = static_cast<std::size_t>(image.width) * 3;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      int chroma = 0, clip = 0, sat = 0;
      for (int dy = 0; dy < 2; ++dy) {
        for (int dx = 0; dx < 2; ++dx) {
          const PixelMeasures m = measure(image.bgr.data() + (2 * y + dy) * stride +
                                          static_cast<std::size_t>(3 * (2 * x + dx)));
          chroma = std::max(chroma, m.chroma);
          clip |= m.clip;
          sat += m.saturated;
        }
      }
      const std::size_t o = static_cast<std::size_t>(y) * w + x;
      out.chroma[o] = static_cast<std::uint8_t>(chroma);
      out.clip[o] = static_cast<std::uint8_t>(clip);
      out.saturated[o] = static_cast<std::uint8_t>(sat);
    }
  }
}

void halfResMaps(const drivers::ColorImage& image, HalfResMaps& out) {
  if (image.width % 2 != 0 || image.height % 2 != 0) {
    halfResMapsReference(image, out);
    return;
  }
  allocate(image, out);
  const int w = out.width, h = out.height;
  const std::size_t stride = static_cast<std::size_t>(image.width) * 3;
  for (int y = 0; y < h; ++y) {
    const std::uint8_t* row0 = image.bgr.data() + static_cast<std::size_t>(2 * y) * stride;
    const std::uint8_t* row1 = row0 + stride;
    const std::size_t o = static_cast<std::size_t>(y) * w;
    std::uint8_t* ob = out.b.data() + o;
    std::uint8_t* og = out.g.data() + o;
    std::uint8_t* orr = out.r.data() + o;
    std::uint8_t* oc = out.chroma.data() + o;
    std::uint8_t* ok = out.clip.data() + o;
    std::uint8_t* os = out.saturated.data() + o;
    int x = 0;
#if CV_SIMD128
    // 16 blocks at a time: per row, 32 pixels as two vectors of 16 (channels apart), each of
    // whose 16-bit lanes holds one block's two pixels side by side.
    const cv::v_uint8x16 one = cv::v_setall_u8(1);
    const cv::v_uint16x8 low_byte = cv::v_setall_u16(0x00FF), two = cv::v_setall_u16(2);
    // Per 16-bit lane: the sum, the larger and the "or" of its two bytes.
    const auto pair_sum = [&](const cv::v_uint8x16& v) {
      const cv::v_uint16x8 u = cv::v_reinterpret_as_u16(v);
      return (u & low_byte) + (u >> 8);
    };
    const auto pair_max = [&](const cv::v_uint8x16& v) {
      const cv::v_uint16x8 u = cv::v_reinterpret_as_u16(v);
      return cv::v_max(u & low_byte, u >> 8);
    };
    const auto pair_or = [&](const cv::v_uint8x16& v) {
      const cv::v_uint16x8 u = cv::v_reinterpret_as_u16(v);
      return (u | (u >> 8)) & low_byte;
    };
    for (; x + 16 <= w; x += 16) {
      cv::v_uint16x8 sb[2], sg[2], sr[2], chroma[2], clip[2], sat[2];  // 8 blocks each
      for (int rr = 0; rr < 2; ++rr) {
        const std::uint8_t* row = (rr == 0 ? row0 : row1) + static_cast<std::size_t>(6 * x);
        for (int half = 0; half < 2; ++half) {
          cv::v_uint8x16 b, g, r;
          cv::v_load_deinterleave(row + 48 * half, b, g, r);  // 16 pixels
          const PixelMeasures16 m = measure16(b, g, r);
          const cv::v_uint8x16& c = m.chroma;
          const cv::v_uint8x16 k = m.clip & one;
          const cv::v_uint8x16 t = m.saturated & one;
          if (rr == 0) {
            sb[half] = pair_sum(b);
            sg[half] = pair_sum(g);
            sr[half] = pair_sum(r);
            chroma[half] = pair_max(c);
            clip[half] = pair_or(k);
            sat[half] = pair_sum(t);
          } else {
            sb[half] += pair_sum(b);
            sg[half] += pair_sum(g);
            sr[half] += pair_sum(r);
            chroma[half] = cv::v_max(chroma[half], pair_max(c));
            clip[half] = clip[half] | pair_or(k);
            sat[half] += pair_sum(t);
          }
        }
      }
      const auto average = [&](const cv::v_uint16x8* sum) {
        return cv::v_pack((sum[0] + two) >> 2, (sum[1] + two) >> 2);
      };
      cv::v_store(ob + x, average(sb));
      cv::v_store(og + x, average(sg));
      cv::v_store(orr + x, average(sr));
      cv::v_store(oc + x, cv::v_pack(chroma[0], chroma[1]));
      cv::v_store(ok + x, cv::v_pack(clip[0], clip[1]));
      cv::v_store(os + x, cv::v_pack(sat[0], sat[1]));
    }
#endif
    for (; x < w; ++x) {
      const std::uint8_t* p[4] = {row0 + 6 * x, row0 + 6 * x + 3, row1 + 6 * x, row1 + 6 * x + 3};
      int sb = 0, sg = 0, sr = 0, chroma = 0, clip = 0, sat = 0;
      for (const std::uint8_t* q : p) {
        sb += q[0];
        sg += q[1];
        sr += q[2];
        const PixelMeasures m = measure(q);
        chroma = std::max(chroma, m.chroma);
        clip |= m.clip;
        sat += m.saturated;
      }
      ob[x] = static_cast<std::uint8_t>((sb + 2) >> 2);
      og[x] = static_cast<std::uint8_t>((sg + 2) >> 2);
      orr[x] = static_cast<std::uint8_t>((sr + 2) >> 2);
      oc[x] = static_cast<std::uint8_t>(chroma);
      ok[x] = static_cast<std::uint8_t>(clip);
      os[x] = static_cast<std::uint8_t>(sat);
    }
  }
}

void classicalSeedRowReference(const std::uint8_t* bgr, int width, std::uint8_t bonus,
                               std::uint8_t* light, std::uint8_t* chroma,
                               std::uint8_t* red_saturated, std::uint8_t* saturated) {
  for (int x = 0; x < width; ++x) {
    const std::uint8_t* c = bgr + 3 * x;
    const PixelMeasures m = measure(c);
    light[x] = static_cast<std::uint8_t>((2 * c[2] + std::min(c[0], c[1])) / 3);
    chroma[x] = static_cast<std::uint8_t>(m.chroma);
    red_saturated[x] = m.clip != 0 ? bonus : 0;
    saturated[x] = m.saturated != 0 ? 255 : 0;
  }
}

void classicalSeedRow(const std::uint8_t* bgr, int width, std::uint8_t bonus, std::uint8_t* light,
                      std::uint8_t* chroma, std::uint8_t* red_saturated, std::uint8_t* saturated) {
  int x = 0;
#if CV_SIMD128
  const cv::v_uint8x16 bonus_v = cv::v_setall_u8(bonus);
  // floor(v / 3) for v <= 765 is (v * 21846) >> 16 exactly (the error stays below 1/128).
  const cv::v_uint16x8 third = cv::v_setall_u16(21846);
  for (; x + 16 <= width; x += 16) {
    cv::v_uint8x16 b, g, r;
    cv::v_load_deinterleave(bgr + 3 * x, b, g, r);
    const cv::v_uint8x16 white = cv::v_min(g, b);
    cv::v_uint16x8 r_lo, r_hi, w_lo, w_hi;
    cv::v_expand(r, r_lo, r_hi);
    cv::v_expand(white, w_lo, w_hi);
    const cv::v_uint16x8 l_lo = cv::v_mul_hi(r_lo + r_lo + w_lo, third);
    const cv::v_uint16x8 l_hi = cv::v_mul_hi(r_hi + r_hi + w_hi, third);
    cv::v_store(light + x, cv::v_pack(l_lo, l_hi));
    const PixelMeasures16 m = measure16(b, g, r);
    cv::v_store(chroma + x, m.chroma);
    cv::v_store(red_saturated + x, m.clip & bonus_v);
    cv::v_store(saturated + x, m.saturated);
  }
#endif
  classicalSeedRowReference(bgr + 3 * x, width - x, bonus, light + x, chroma + x, red_saturated + x,
                            saturated + x);
}

}  // namespace laserbt::perception
