// The classical laser-spot detector. Method: perception/DETECTOR.md.

#include <opencv2/core.hpp>
#include <opencv2/core/hal/intrin.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "perception/detector_features.h"
#include "perception/half_res_maps.h"
#include "perception/mask_regions.h"
#include "perception/spot_detector.h"

namespace laserbt::perception {

namespace {

class ClassicalDetector final : public SpotDetector {
 public:
  explicit ClassicalDetector(const ClassicalDetectorParams& p) : p_(p) {
    if (p.background_window_px < 3 || p.background_window_px % 2 == 0) {
      throw std::invalid_argument(
          "ClassicalDetector: background_window_px must be odd and >= 3, got " +
          std::to_string(p.background_window_px));
    }
    if (!(p.min_radius_px > 0.0) || !(p.max_radius_px > p.min_radius_px) ||
        !(p.max_radius_px <= 1000.0)) {
      throw std::invalid_argument(
          "ClassicalDetector: need 0 < min_radius_px < max_radius_px <= 1000, got " +
          std::to_string(p.min_radius_px) + " and " + std::to_string(p.max_radius_px));
    }
    for (const ScoreTree& t : p.model) {
      for (const int feature : {t.feature, t.below_feature, t.above_feature}) {
        if (feature < 0 || feature >= static_cast<int>(kClassicalFeatureCount)) {
          throw std::invalid_argument("ClassicalDetector: model tree uses feature " +
                                      std::to_string(feature) + ", features are 0.." +
                                      std::to_string(kClassicalFeatureCount - 1));
        }
      }
    }
    if (p.max_seeds < 1) {
      throw std::invalid_argument("ClassicalDetector: max_seeds must be >= 1, got " +
                                  std::to_string(p.max_seeds));
    }
    if (p.max_candidates < 1) {
      throw std::invalid_argument("ClassicalDetector: max_candidates must be >= 1, got " +
                                  std::to_string(p.max_candidates));
    }
  }

  std::string name() const override { return "classical"; }

  DetectStatus detect(const drivers::ColorImage& image,
                      std::vector<SpotCandidate>& candidates) override {
    candidates.clear();
    features_.clear();
    if (!image.wellFormed()) {
      return DetectStatus::kInvalidImage;
    }
    const cv::Mat bgr(image.height, image.width, CV_8UC3,
                      const_cast<std::uint8_t*>(image.bgr.data()));
    findSeeds(bgr);
    weak_bright_.clear();
    for (const Seed& s : seeds_) {
      SpotFeatures f;
      if (!measure(bgr, s, f)) continue;
      f.confidence = score(f);
      if (f.confidence < p_.min_confidence) {
        if (!f.chroma_seed && f.confidence > 0.0) weak_bright_.push_back(f);
        continue;
      }
      features_.push_back(f);
    }
    std::sort(features_.begin(), features_.end(), [](const SpotFeatures& a, const SpotFeatures& b) {
      return a.confidence > b.confidence;
    });
    // Two seeds of one spot (core and a halo lobe) give near-identical candidates: keep the
    // best confidence. When the best came from the red-chroma map (a lobe of the halo, off
    // centre on printed paper) and a brightness blob of the same spot was also measured, the
    // brightness blob's centroid is the beam centre: report that position.
    from_chroma_.clear();
    for (const SpotFeatures& f : features_) {
      bool duplicate = false;
      for (std::size_t i = 0; i < candidates.size(); ++i) {
        SpotCandidate& c = candidates[i];
        if ((c.pixel - f.pixel).norm() >= std::max({3.0, c.radius_px, f.radius_px})) continue;
        duplicate = true;
        if (from_chroma_[i] && !f.chroma_seed) {
          c.pixel = f.pixel;
          c.radius_px = f.radius_px;
          from_chroma_[i] = false;
        }
        break;
      }
      if (duplicate) continue;
      if (static_cast<int>(candidates.size()) >= p_.max_candidates) continue;
      candidates.push_back({f.pixel, f.confidence, f.radius_px});
      from_chroma_.push_back(f.chroma_seed);
    }
    // The brightness blob of a spot may score below min_confidence while its halo lobe scores
    // above (a white core on white paper): its centroid is still the better position.
    for (std::size_t i = 0; i < candidates.size(); ++i) {
      if (!from_chroma_[i]) continue;
      SpotCandidate& c = candidates[i];
      const SpotFeatures* best = nullptr;
      for (const SpotFeatures& f : weak_bright_) {
        if ((c.pixel - f.pixel).norm() >= std::max({3.0, c.radius_px, f.radius_px})) continue;
        if (best == nullptr || f.confidence > best->confidence) best = &f;
      }
      if (best != nullptr) {
        c.pixel = best->pixel;
        c.radius_px = best->radius_px;
      }
    }
    return DetectStatus::kOk;
  }

  const std::vector<SpotFeatures>& features() const { return features_; }

 private:
  // Seed ranking (see findSeeds): bonus for a red-clipped pixel nearby, and the base strength
  // of a small saturated region, below a typical spot's bright + red response.
  static constexpr std::uint8_t kRedSaturatedBonus = 80;
  static constexpr double kSaturatedSeedStrength = 160.0;
  // Streaks (motion blur): blobs at least this elongated are re-grown at this share of the
  // contrast to find the whole streak.
  static constexpr double kStreakElongation = 2.5;
  static constexpr double kStreakLevelShare = 0.25;
  static constexpr double kStreakMinGrowth = 1.3;  // the streak must be this much larger
  static constexpr double kStreakMaxGrowth = 5.0;  // and at most this much

  struct Seed {
    cv::Point2d center;   // full-resolution pixel
    double strength;      // top-hat peak [8-bit levels]
    bool chroma = false;  // found on the red-chroma map
  };

  // Half resolution: 2x2 averages keep a 2-3 px core visible while quartering the work. Seeds
  // are local maxima of a white top-hat (the brightness minus its morphological opening) on a
  // red-weighted brightness: small bright things stand out, large bright areas do not.
  void findSeeds(const cv::Mat& bgr) {
    seeds_.clear();
    cv::resize(bgr, half_, cv::Size(bgr.cols / 2, bgr.rows / 2), 0, 0, cv::INTER_AREA);
    light_.create(half_.size(), CV_8U);
    chroma_.create(half_.size(), CV_8U);
    red_saturated_.create(half_.size(), CV_8U);
    mask_.create(half_.size(), CV_8U);
    // Red clipped while green and blue are not (red_saturated_): the edge of an over-exposed
    // laser core (on white paper too, where the core itself is white). Highlights and white
    // LEDs clip all channels together. All channels saturated (mask_): for seeds 2.
    for (int y = 0; y < half_.rows; ++y) {
      classicalSeedRow(half_.ptr<std::uint8_t>(y), half_.cols, kRedSaturatedBonus,
                       light_.ptr<std::uint8_t>(y), chroma_.ptr<std::uint8_t>(y),
                       red_saturated_.ptr<std::uint8_t>(y), mask_.ptr<std::uint8_t>(y));
    }
    const int k = p_.background_window_px;
    if (kernel_.rows != k) kernel_ = cv::getStructuringElement(cv::MORPH_RECT, cv::Size(k, k));
    cv::morphologyEx(light_, tophat_, cv::MORPH_TOPHAT, kernel_, cv::Point(-1, -1), 1,
                     cv::BORDER_REPLICATE);
    cv::morphologyEx(chroma_, chroma_tophat_, cv::MORPH_TOPHAT, kernel_, cv::Point(-1, -1), 1,
                     cv::BORDER_REPLICATE);
    cv::dilate(tophat_, dilated_, cv::Mat(), cv::Point(-1, -1), 1, cv::BORDER_REPLICATE);
    cv::dilate(chroma_tophat_, chroma_max_, cv::Mat(), cv::Point(-1, -1), 1, cv::BORDER_REPLICATE);
    // A spot is small, bright AND has a small red halo, textures and highlights rarely both:
    // seeds are ranked by their own top-hat plus the other map's top-hat nearby (5x5 at half
    // resolution, the halo reach), so the cap on seeds keeps the spot on busy images.
    cv::dilate(chroma_max_, chroma_near_, cv::Mat(), cv::Point(-1, -1), 1, cv::BORDER_REPLICATE);
    cv::dilate(red_saturated_, red_saturated_near_, kernel_, cv::Point(-1, -1), 1,
               cv::BORDER_REPLICATE);
    cv::add(chroma_near_, red_saturated_near_, chroma_near_);  // saturating 8-bit sum
    // Seeds 1: local maxima (3x3) of the top-hat. Maxima, not connected regions: on a busy
    // texture the thresholded top-hat merges into large regions that would hide a spot.
    const int min_light = p_.seed_min_red;
    const int min_contrast = p_.seed_min_contrast;
    for (int y = 0; y < light_.rows; ++y) {
      const std::uint8_t* v = light_.ptr<std::uint8_t>(y);
      const std::uint8_t* t = tophat_.ptr<std::uint8_t>(y);
      const std::uint8_t* d = dilated_.ptr<std::uint8_t>(y);
      const std::uint8_t* t_up = tophat_.ptr<std::uint8_t>(std::max(0, y - 1));
      const std::uint8_t* red = chroma_near_.ptr<std::uint8_t>(y);
      for (int x = 0; x < light_.cols; ++x) {
        const int skip = noSeedRun(t, d, v, x, light_.cols, min_contrast, min_light);
        if (skip > 0) {
          x += skip - 1;
          continue;
        }
        if (t[x] < min_contrast || t[x] != d[x] || v[x] < min_light) continue;
        // One seed per plateau: skip when the left or upper neighbour is the same maximum.
        if ((x > 0 && t[x - 1] == t[x]) || (y > 0 && t_up[x] == t[x])) continue;
        seeds_.push_back({cv::Point2d(x * 2.0 + 0.5, y * 2.0 + 0.5), t[x] + v[x] / 8.0 + red[x]});
      }
    }
    // Seeds 3: local maxima of the red-chroma top-hat. On white paper in bright light the
    // core cannot get brighter; the spot shows as a small red tint only.
    const int min_chroma = p_.seed_min_chroma;
    for (int y = 0; y < chroma_.rows; ++y) {
      const std::uint8_t* t = chroma_tophat_.ptr<std::uint8_t>(y);
      const std::uint8_t* d = chroma_max_.ptr<std::uint8_t>(y);
      const std::uint8_t* t_up = chroma_tophat_.ptr<std::uint8_t>(std::max(0, y - 1));
      const std::uint8_t* bright = dilated_.ptr<std::uint8_t>(y);
      for (int x = 0; x < chroma_.cols; ++x) {
        const int skip = noSeedRun(t, d, nullptr, x, chroma_.cols, min_chroma, 0);
        if (skip > 0) {
          x += skip - 1;
          continue;
        }
        if (t[x] < min_chroma || t[x] != d[x]) continue;
        if ((x > 0 && t[x - 1] == t[x]) || (y > 0 && t_up[x] == t[x])) continue;
        seeds_.push_back({cv::Point2d(x * 2.0 + 0.5, y * 2.0 + 0.5),
                          static_cast<double>(t[x]) + bright[x], true});
      }
    }
    // Seeds 2: small saturated regions. Next to a bright area the top-hat of a saturated core
    // can be small; large saturated areas (white surfaces in bright light) are not spots.
    const double max_area_half = 2.0 * M_PI * 0.25 * p_.max_radius_px * p_.max_radius_px;
    findSaturatedRegions();
    for (const MaskRegion& r : regions_) {
      if (r.area > max_area_half) continue;
      const double cx_half = static_cast<double>(r.sum_x) / r.area;
      const double cy_half = static_cast<double>(r.sum_y) / r.area;
      const int hx = static_cast<int>(cx_half + 0.5);
      const int hy = static_cast<int>(cy_half + 0.5);
      seeds_.push_back({cv::Point2d(cx_half * 2.0 + 0.5, cy_half * 2.0 + 0.5),
                        kSaturatedSeedStrength +
                            chroma_near_.at<std::uint8_t>(std::min(hy, chroma_near_.rows - 1),
                                                          std::min(hx, chroma_near_.cols - 1))});
    }
    // Bounded work on busy images: the strongest top-hat responses first.
    const auto kMaxSeeds = static_cast<std::size_t>(p_.max_seeds);
    if (seeds_.size() > kMaxSeeds) {
      std::partial_sort(seeds_.begin(), seeds_.begin() + kMaxSeeds, seeds_.end(),
                        [](const Seed& a, const Seed& b) { return a.strength > b.strength; });
      seeds_.resize(kMaxSeeds);
    }
  }

  // How many pixels from x on (a run of 16, or of 8 without SIMD, starting at a multiple of it)
  // can hold no seed of a scan: none has a top-hat t >= level equal to its 3x3 maximum d and,
  // with `v`, v >= min_v. 0 when some may (the exact test then decides pixel by pixel) or x does
  // not start a whole run.
  static int noSeedRun(const std::uint8_t* t, const std::uint8_t* d, const std::uint8_t* v, int x,
                       int cols, int level, int min_v) {
#if CV_SIMD128
    if (x % 16 != 0 || x + 16 > cols) return 0;
    const auto u8 = [](int value) {
      return cv::v_setall_u8(static_cast<std::uint8_t>(std::clamp(value, 0, 255)));
    };
    const cv::v_uint8x16 tx = cv::v_load(t + x);
    cv::v_uint8x16 maybe = (tx >= u8(level)) & (tx == cv::v_load(d + x));
    if (v != nullptr) maybe = maybe & (cv::v_load(v + x) >= u8(min_v));
    return cv::v_check_any(maybe) ? 0 : 16;
#else
    (void)d;
    (void)v;
    (void)min_v;
    if (x % 8 != 0 || x + 8 > cols) return 0;
    return anyAtLeast(t + x, level) ? 0 : 8;
#endif
  }

  // Whether any of the 8 bytes at p is >= level (1..128), eight at a time: adding 128 - level
  // to each byte sets its top bit exactly when the byte is >= level (a carry into the next
  // byte can only report a false "yes", which the caller's per-byte test then rejects).
  // Outside 1..128 it always answers "yes".
  static bool anyAtLeast(const std::uint8_t* p, int level) {
    if (level < 1 || level > 128) return true;
    std::uint64_t w;
    std::memcpy(&w, p, sizeof(w));
    const std::uint64_t ones = 0x0101010101010101ULL;
    return ((w | (w + ones * static_cast<std::uint64_t>(128 - level))) & (ones * 0x80)) != 0;
  }

  // 8-connected regions of mask_ (mask_regions.h), in the order of their first 2x2 block in
  // a block-row scan: the label order of OpenCV's block-based labelling that a flood fill
  // replaced first (cv::connectedComponents costs about 0.5 ms per half-resolution frame even
  // on an empty mask), kept so that the seeds stay where they were.
  void findSaturatedRegions() {
    saturated_.label(mask_.ptr<std::uint8_t>(0), mask_.cols, mask_.rows, mask_.step[0]);
    regions_ = saturated_.regions();
    std::sort(regions_.begin(), regions_.end(), [](const MaskRegion& a, const MaskRegion& b) {
      return a.block_order < b.block_order;
    });
  }

  // Full-resolution measurement in a window around the seed: local background from the
  // window border (medians), the connected bright blob around the peak, its weighted centroid,
  // its white (saturated) core and the red ring just outside it.
  bool measure(const cv::Mat& bgr, const Seed& seed, SpotFeatures& f) {
    return seed.chroma ? measureAs<true>(bgr, seed, f) : measureAs<false>(bgr, seed, f);
  }

  template <bool kChroma>
  bool measureAs(const cv::Mat& bgr, const Seed& seed, SpotFeatures& f) {
    const int half = static_cast<int>(std::ceil(p_.max_radius_px)) + 4;
    const int cx = static_cast<int>(std::lround(seed.center.x));
    const int cy = static_cast<int>(std::lround(seed.center.y));
    const int x0 = std::max(0, cx - half), x1 = std::min(bgr.cols - 1, cx + half);
    const int y0 = std::max(0, cy - half), y1 = std::min(bgr.rows - 1, cy + half);
    const int w = x1 - x0 + 1, h = y1 - y0 + 1;
    if (w < 5 || h < 5) return false;
    auto at = [&](int x, int y) -> const cv::Vec3b& { return bgr.ptr<cv::Vec3b>(y)[x]; };
    // What "spot light" means for this seed: brightness (red-weighted, white cores count), or
    // red chroma for seeds found on the chroma map (a red tint on an already bright surface).
    constexpr bool chroma = kChroma;
    auto light = [](const cv::Vec3b& c) {
      if constexpr (kChroma) {
        return std::max(0, 2 * (c[2] - std::max(c[0], c[1])));
      } else {
        return c[2] + std::min(c[0], c[1]) / 2;
      }
    };

    // Medians of the border by counting (values are 8-bit levels; the red excess is offset by
    // 255): the same element nth_element would pick, without sorting.
    hist_r_.fill(0);
    hist_white_.fill(0);
    hist_excess_.fill(0);
    int border_n = 0;
    auto add_border = [&](int x, int y) {
      const cv::Vec3b& c = at(x, y);
      ++hist_r_[c[2]];
      ++hist_white_[std::min(c[0], c[1])];
      ++hist_excess_[c[2] - std::max(c[0], c[1]) + 255];
      ++border_n;
    };
    for (int x = x0; x <= x1; ++x) {
      add_border(x, y0);
      add_border(x, y1);
    }
    for (int y = y0 + 1; y < y1; ++y) {
      add_border(x0, y);
      add_border(x1, y);
    }
    const double bg_r = countedMedian(hist_r_.data(), hist_r_.size(), border_n);
    const double bg_white = countedMedian(hist_white_.data(), hist_white_.size(), border_n);
    const double bg_excess =
        countedMedian(hist_excess_.data(), hist_excess_.size(), border_n) - 255.0;
    const double base = chroma ? std::max(0.0, 2.0 * bg_excess) : bg_r + bg_white / 2;

    // Peak nearest the seed: the brightest "spot light" pixel in the seed's neighbourhood.
    int px = cx, py = cy, peak = -1;
    for (int y = std::max(y0, cy - 3); y <= std::min(y1, cy + 3); ++y) {
      for (int x = std::max(x0, cx - 3); x <= std::min(x1, cx + 3); ++x) {
        const int v = light(at(x, y));
        if (v > peak) {
          peak = v;
          px = x;
          py = y;
        }
      }
    }
    const double contrast = peak - base;
    if (contrast < p_.seed_min_contrast) return false;

    // Connected blob above a share of the contrast, grown from the peak (4-neighbours). Half
    // the contrast is the FWHM region; when that region runs into the window border (a spot on
    // white paper whose red halo saturates R, so the paper is almost as "light" as the core),
    // the blob is re-grown at higher levels until it is the core alone.
    constexpr double kLevels[] = {0.5, 0.75, 0.9};
    BlobMoments b;
    double level = 0.0, level_share = 0.0;
    const double max_area = M_PI * p_.max_radius_px * p_.max_radius_px;
    for (const double share : kLevels) {
      level_share = share;
      level = base + share * contrast;
      // Before the last level a blob that touches the border or outgrows max_radius_px is
      // re-grown anyway: stop growing it as soon as that is known. At the last level only an
      // outgrown blob stops early (it is not a spot: no candidate).
      const bool last = share == kLevels[std::size(kLevels) - 1];
      growBlob(bgr, light, px, py, x0, y0, x1, y1, level, base + 0.8 * contrast, max_area, !last,
               b);
      if (b.touches == 0 && b.area <= max_area) break;
    }
    if (b.area > max_area) return false;
    const double sw = b.sw, sx = b.sx, sy = b.sy, sxx = b.sxx, syy = b.syy, sxy = b.sxy;
    const int area = b.area, saturated = b.saturated, core_n = b.core_n, touches = b.touches;
    const double core_white = b.core_white, core_red = b.core_red;
    const double mx = sx / sw, my = sy / sw;
    const double vxx = sxx / sw - mx * mx, vyy = syy / sw - my * my, vxy = sxy / sw - mx * my;
    const double tr = vxx + vyy, det = vxx * vyy - vxy * vxy;
    const double disc = std::sqrt(std::max(0.0, tr * tr / 4 - det));
    const double l1 = tr / 2 + disc, l2 = std::max(0.02, tr / 2 - disc);
    f.pixel = {mx, my};
    f.area_px = area;
    f.radius_px = std::sqrt(area / M_PI);
    f.elongation = std::sqrt(std::max(l1, 0.02) / l2);
    f.fill = area / (4.0 * M_PI * std::sqrt(std::max(det, 1e-4)) + 1.0);
    f.contrast = contrast;
    f.core_white = core_n > 0 ? core_white / core_n : 0.0;
    f.core_red = core_n > 0 ? core_red / core_n : 0.0;
    f.saturated = static_cast<double>(saturated) / area;
    f.touches_border = static_cast<double>(touches) / area;
    f.background_red = bg_r;
    f.background_white = bg_white;
    f.background_excess = bg_excess;
    f.chroma_seed = chroma;
    f.level_share = level_share;
    f.length_px = std::sqrt(12.0 * std::max(l1, 0.0));  // a uniform bar of length L: L^2 / 12

    // Ring: pixels between 1 and 3 px outside the blob's radius, not in the blob.
    const double r_in = f.radius_px + 0.5, r_out = f.radius_px + 3.0;
    double ring_excess = 0, ring_r = 0, ring_white = 0;
    int ring_n = 0, ring_red_sat = 0;
    for (int y = std::max(y0, static_cast<int>(my - r_out));
         y <= std::min(y1, static_cast<int>(my + r_out) + 1); ++y) {
      for (int x = std::max(x0, static_cast<int>(mx - r_out));
           x <= std::min(x1, static_cast<int>(mx + r_out) + 1); ++x) {
        const double d2 = (x - mx) * (x - mx) + (y - my) * (y - my);
        if (d2 < r_in * r_in || d2 > r_out * r_out) continue;
        if (visited_[(y - y0) * w + (x - x0)] == 1 && light(at(x, y)) >= level) continue;
        const cv::Vec3b& c = at(x, y);
        ring_excess += c[2] - std::max(c[0], c[1]);
        ring_r += c[2];
        ring_white += std::min(c[0], c[1]);
        if (c[2] >= 250 && std::min(c[0], c[1]) < 250) ++ring_red_sat;
        ++ring_n;
      }
    }
    if (ring_n > 0) {
      f.halo_excess = ring_excess / ring_n - bg_excess;
      f.halo_red = ring_r / ring_n - bg_r;
      f.halo_white = ring_white / ring_n - bg_white;
      f.ring_red_saturated = static_cast<double>(ring_red_sat) / ring_n;
    }

    // Motion blur: an elongated blob is often one bright stretch of a streak whose brightness
    // varies along its length; the spot (the label, the beam at mid-exposure) is the centre of
    // the whole streak. Re-grown at a low share of the contrast, the streak joins up; its
    // centroid is taken when it stays inside a window twice the measurement window (the seed
    // may lie at one end of the streak).
    if (f.elongation >= kStreakElongation) {
      const int sx0 = std::max(0, cx - 2 * half), sx1 = std::min(bgr.cols - 1, cx + 2 * half);
      const int sy0 = std::max(0, cy - 2 * half), sy1 = std::min(bgr.rows - 1, cy + 2 * half);
      BlobMoments st;
      growBlob(bgr, light, px, py, sx0, sy0, sx1, sy1, base + kStreakLevelShare * contrast,
               std::numeric_limits<double>::infinity(), std::min(max_area, kStreakMaxGrowth * area),
               true, st);
      if (st.touches == 0 && st.area <= max_area && st.area >= kStreakMinGrowth * area) {
        // Shape from the weighted moments, position from the unweighted centroid: along a
        // streak the brightness follows the beam's speed and the exposure, not its centre.
        const double smx = st.sx / st.sw, smy = st.sy / st.sw;
        const double sxx_c = st.sxx / st.sw - smx * smx, syy_c = st.syy / st.sw - smy * smy;
        const double sxy_c = st.sxy / st.sw - smx * smy;
        const double s_tr = sxx_c + syy_c, s_det = sxx_c * syy_c - sxy_c * sxy_c;
        const double s_disc = std::sqrt(std::max(0.0, s_tr * s_tr / 4 - s_det));
        const double s_l1 = s_tr / 2 + s_disc, s_l2 = std::max(0.02, s_tr / 2 - s_disc);
        // Still a streak (thin), not the surface around a spot flooded at the low level.
        if (std::sqrt(std::max(s_l1, 0.02) / s_l2) < kStreakElongation ||
            st.area > kStreakMaxGrowth * area) {
          return true;
        }
        f.pixel = {static_cast<double>(st.ux) / st.area, static_cast<double>(st.uy) / st.area};
        f.length_px = std::sqrt(12.0 * std::max(s_l1, 0.0));
        f.streak_growth = static_cast<double>(st.area) / area;
      }
    }
    return true;
  }

  struct BlobMoments {
    double sw = 0, sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0;
    long ux = 0, uy = 0;  // unweighted pixel sums
    int area = 0, saturated = 0, core_n = 0, touches = 0;
    double core_white = 0, core_red = 0;
  };

  // Grows the 4-connected region of `light` >= `level` from (px, py) inside the window and
  // accumulates its weighted moments. visited_: 1 in the blob, 2 next to it. The growth stops
  // early (moments incomplete) once the area exceeds abort_area [px^2] or, with
  // abort_on_border, once the blob touches the window border.
  template <typename Light>
  void growBlob(const cv::Mat& bgr, const Light& light, int px, int py, int x0, int y0, int x1,
                int y1, double level, double core_level, double abort_area, bool abort_on_border,
                BlobMoments& b) {
    b = BlobMoments{};
    const int w = x1 - x0 + 1, h = y1 - y0 + 1;
    auto at = [&](int x, int y) -> const cv::Vec3b& { return bgr.ptr<cv::Vec3b>(y)[x]; };
    visited_.assign(static_cast<std::size_t>(w) * h, 0);
    // The stack holds window coordinates packed as ly * 65536 + lx (no division per pixel).
    stack_.clear();
    stack_.push_back((py - y0) * 65536 + (px - x0));
    visited_[static_cast<std::size_t>((py - y0) * w + (px - x0))] = 1;
    while (!stack_.empty()) {
      const int packed = stack_.back();
      stack_.pop_back();
      const int x = x0 + (packed & 0xffff), y = y0 + (packed >> 16);
      const cv::Vec3b& c = at(x, y);
      const double v = light(c);
      const double wgt = v - level + 1.0;
      b.sw += wgt;
      b.sx += wgt * x;
      b.sy += wgt * y;
      b.sxx += wgt * x * x;
      b.syy += wgt * y * y;
      b.sxy += wgt * x * y;
      b.ux += x;
      b.uy += y;
      ++b.area;
      if (std::min({c[0], c[1], c[2]}) >= 240) ++b.saturated;
      if (v >= core_level) {
        b.core_white += std::min(c[0], c[1]);
        b.core_red += c[2] - std::min(c[0], c[1]);
        ++b.core_n;
      }
      if (x == x0 || x == x1 || y == y0 || y == y1) ++b.touches;
      if (b.area > abort_area || (abort_on_border && b.touches > 0)) return;
      const int nx[4] = {x - 1, x + 1, x, x};
      const int ny[4] = {y, y, y - 1, y + 1};
      for (int k = 0; k < 4; ++k) {
        if (nx[k] < x0 || nx[k] > x1 || ny[k] < y0 || ny[k] > y1) continue;
        const int j = (ny[k] - y0) * w + (nx[k] - x0);
        if (visited_[j] != 0) continue;
        visited_[j] = 1;
        if (light(at(nx[k], ny[k])) >= level) {
          stack_.push_back((ny[k] - y0) * 65536 + (nx[k] - x0));
        } else {
          visited_[j] = 2;
        }
      }
    }
  }

  // The element of rank n / 2 (0-based) of n values given as counts per value.
  static int countedMedian(const std::uint16_t* counts, std::size_t size, int n) {
    int seen = 0;
    for (std::size_t v = 0; v < size; ++v) {
      seen += counts[v];
      if (seen > n / 2) return static_cast<int>(v);
    }
    return 0;
  }

  // Boosted depth-2 tree score over the features (fitted on rendered tuning sets;
  // DETECTOR.md).
  double score(const SpotFeatures& f) const {
    if (f.radius_px > p_.max_radius_px || f.radius_px < p_.min_radius_px) return 0.0;
    const std::array<double, kClassicalFeatureCount> x = featureVector(f);
    double z = p_.model_bias;
    for (const ScoreTree& t : p_.model) {
      // Selects rather than branches: the comparisons are unpredictable.
      const int above = x[static_cast<std::size_t>(t.feature)] >= t.threshold ? 1 : 0;
      const int child_feature = above != 0 ? t.above_feature : t.below_feature;
      const double child_threshold = above != 0 ? t.above_threshold : t.below_threshold;
      const int child_above = x[static_cast<std::size_t>(child_feature)] >= child_threshold ? 1 : 0;
      z += t.leaf[static_cast<std::size_t>(2 * above + child_above)];
    }
    return 1.0 / (1.0 + std::exp(-z));
  }

  ClassicalDetectorParams p_;
  cv::Mat half_, light_, chroma_, tophat_, chroma_tophat_, dilated_, chroma_max_, chroma_near_,
      red_saturated_, red_saturated_near_, kernel_, mask_;
  std::vector<Seed> seeds_;
  MaskRegions saturated_;
  std::vector<MaskRegion> regions_;
  std::array<std::uint16_t, 256> hist_r_{}, hist_white_{};
  std::array<std::uint16_t, 511> hist_excess_{};
  std::vector<int> stack_;
  std::vector<std::uint8_t> visited_;
  std::vector<bool> from_chroma_;
  std::vector<SpotFeatures> features_, weak_bright_;
};

}  // namespace

std::unique_ptr<SpotDetector> makeClassicalDetector(const ClassicalDetectorParams& params) {
  return std::make_unique<ClassicalDetector>(params);
}

}  // namespace laserbt::perception

namespace laserbt::perception {

bool lastClassicalFeatures(const SpotDetector& detector, std::vector<SpotFeatures>& out) {
  const auto* classical = dynamic_cast<const ClassicalDetector*>(&detector);
  if (classical == nullptr) return false;
  out = classical->features();
  return true;
}

}  // namespace laserbt::perception
