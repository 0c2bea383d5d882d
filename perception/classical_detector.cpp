// The classical laser-spot detector. Method: perception/DETECTOR.md.

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "perception/detector_features.h"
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
    if (!(p.min_radius_px > 0.0) || !(p.max_radius_px > p.min_radius_px)) {
      throw std::invalid_argument(
          "ClassicalDetector: need 0 < min_radius_px < max_radius_px, got " +
          std::to_string(p.min_radius_px) + " and " + std::to_string(p.max_radius_px));
    }
    for (const ScoreStump& st : p.model) {
      if (st.feature < 0 || st.feature >= static_cast<int>(kClassicalFeatureCount)) {
        throw std::invalid_argument("ClassicalDetector: model stump uses feature " +
                                    std::to_string(st.feature) + ", features are 0.." +
                                    std::to_string(kClassicalFeatureCount - 1));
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
    if (image.width <= 0 || image.height <= 0 ||
        image.bgr.size() != static_cast<std::size_t>(image.width) * image.height * 3) {
      return DetectStatus::kInvalidImage;
    }
    const cv::Mat bgr(image.height, image.width, CV_8UC3,
                      const_cast<std::uint8_t*>(image.bgr.data()));
    findSeeds(bgr);
    for (const Seed& s : seeds_) {
      SpotFeatures f;
      if (!measure(bgr, s, f)) continue;
      f.confidence = score(f);
      if (f.confidence < p_.min_confidence) continue;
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
    return DetectStatus::kOk;
  }

  const std::vector<SpotFeatures>& features() const { return features_; }

 private:
  // Seed ranking (see findSeeds): bonus for a red-clipped pixel nearby, and the base strength
  // of a small saturated region, below a typical spot's bright + red response.
  static constexpr std::uint8_t kRedSaturatedBonus = 80;
  static constexpr double kSaturatedSeedStrength = 160.0;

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
    for (int y = 0; y < half_.rows; ++y) {
      const cv::Vec3b* c = half_.ptr<cv::Vec3b>(y);
      std::uint8_t* v = light_.ptr<std::uint8_t>(y);
      std::uint8_t* e = chroma_.ptr<std::uint8_t>(y);
      std::uint8_t* rs = red_saturated_.ptr<std::uint8_t>(y);
      for (int x = 0; x < half_.cols; ++x) {
        const int white = std::min(c[x][0], c[x][1]);
        v[x] = static_cast<std::uint8_t>((2 * c[x][2] + white) / 3);
        e[x] = static_cast<std::uint8_t>(std::max(0, c[x][2] - std::max(c[x][0], c[x][1])));
        // Red clipped while green and blue are not: the edge of an over-exposed laser core
        // (on white paper too, where the core itself is white). Highlights and white LEDs
        // clip all channels together.
        rs[x] = c[x][2] >= 248 && white + 6 <= c[x][2] ? kRedSaturatedBonus : 0;
      }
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
    mask_.create(light_.size(), CV_8U);
    for (int y = 0; y < light_.rows; ++y) {
      const std::uint8_t* v = light_.ptr<std::uint8_t>(y);
      const std::uint8_t* t = tophat_.ptr<std::uint8_t>(y);
      const std::uint8_t* d = dilated_.ptr<std::uint8_t>(y);
      const std::uint8_t* t_up = tophat_.ptr<std::uint8_t>(std::max(0, y - 1));
      const std::uint8_t* red = chroma_near_.ptr<std::uint8_t>(y);
      const cv::Vec3b* c = half_.ptr<cv::Vec3b>(y);
      std::uint8_t* m = mask_.ptr<std::uint8_t>(y);
      for (int x = 0; x < light_.cols; ++x) {
        m[x] = std::min({c[x][0], c[x][1], c[x][2]}) >= 245 ? 255 : 0;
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
        if (t[x] < min_chroma || t[x] != d[x]) continue;
        if ((x > 0 && t[x - 1] == t[x]) || (y > 0 && t_up[x] == t[x])) continue;
        seeds_.push_back({cv::Point2d(x * 2.0 + 0.5, y * 2.0 + 0.5),
                          static_cast<double>(t[x]) + bright[x], true});
      }
    }
    // Seeds 2: small saturated regions. Next to a bright area the top-hat of a saturated core
    // can be small; large saturated areas (white surfaces in bright light) are not spots.
    const double max_area_half = 2.0 * M_PI * 0.25 * p_.max_radius_px * p_.max_radius_px;
    const int n = cv::connectedComponentsWithStats(mask_, labels_, stats_, centroids_, 8, CV_32S);
    for (int i = 1; i < n; ++i) {
      if (stats_.at<int>(i, cv::CC_STAT_AREA) > max_area_half) continue;
      const int hx = static_cast<int>(centroids_.at<double>(i, 0) + 0.5);
      const int hy = static_cast<int>(centroids_.at<double>(i, 1) + 0.5);
      seeds_.push_back({cv::Point2d(centroids_.at<double>(i, 0) * 2.0 + 0.5,
                                    centroids_.at<double>(i, 1) * 2.0 + 0.5),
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

  // Full-resolution measurement in a window around the seed: local background from the
  // window border (medians), the connected bright blob around the peak, its weighted centroid,
  // its white (saturated) core and the red ring just outside it.
  bool measure(const cv::Mat& bgr, const Seed& seed, SpotFeatures& f) {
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
    const bool chroma = seed.chroma;
    auto light = [chroma](const cv::Vec3b& c) {
      return chroma ? std::max(0, 2 * (c[2] - std::max(c[0], c[1])))
                    : c[2] + std::min(c[0], c[1]) / 2;
    };

    border_r_.clear();
    border_white_.clear();
    border_excess_.clear();
    auto add_border = [&](int x, int y) {
      const cv::Vec3b& c = at(x, y);
      border_r_.push_back(c[2]);
      border_white_.push_back(std::min(c[0], c[1]));
      border_excess_.push_back(c[2] - std::max(c[0], c[1]));
    };
    for (int x = x0; x <= x1; ++x) {
      add_border(x, y0);
      add_border(x, y1);
    }
    for (int y = y0 + 1; y < y1; ++y) {
      add_border(x0, y);
      add_border(x1, y);
    }
    const double bg_r = median(border_r_), bg_white = median(border_white_);
    const double bg_excess = median(border_excess_);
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
    for (const double share : kLevels) {
      level_share = share;
      level = base + share * contrast;
      growBlob(bgr, light, px, py, x0, y0, x1, y1, level, base + 0.8 * contrast, b);
      if (b.touches == 0 && std::sqrt(b.area / M_PI) <= p_.max_radius_px) break;
    }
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
    return true;
  }

  struct BlobMoments {
    double sw = 0, sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0;
    int area = 0, saturated = 0, core_n = 0, touches = 0;
    double core_white = 0, core_red = 0;
  };

  // Grows the 4-connected region of `light` >= `level` from (px, py) inside the window and
  // accumulates its weighted moments. visited_: 1 in the blob, 2 next to it.
  template <typename Light>
  void growBlob(const cv::Mat& bgr, const Light& light, int px, int py, int x0, int y0, int x1,
                int y1, double level, double core_level, BlobMoments& b) {
    b = BlobMoments{};
    const int w = x1 - x0 + 1, h = y1 - y0 + 1;
    auto at = [&](int x, int y) -> const cv::Vec3b& { return bgr.ptr<cv::Vec3b>(y)[x]; };
    visited_.assign(static_cast<std::size_t>(w) * h, 0);
    stack_.clear();
    stack_.push_back((py - y0) * w + (px - x0));
    visited_[stack_.back()] = 1;
    while (!stack_.empty()) {
      const int i = stack_.back();
      stack_.pop_back();
      const int x = x0 + i % w, y = y0 + i / w;
      const cv::Vec3b& c = at(x, y);
      const double v = light(c);
      const double wgt = v - level + 1.0;
      b.sw += wgt;
      b.sx += wgt * x;
      b.sy += wgt * y;
      b.sxx += wgt * x * x;
      b.syy += wgt * y * y;
      b.sxy += wgt * x * y;
      ++b.area;
      if (std::min({c[0], c[1], c[2]}) >= 240) ++b.saturated;
      if (v >= core_level) {
        b.core_white += std::min(c[0], c[1]);
        b.core_red += c[2] - std::min(c[0], c[1]);
        ++b.core_n;
      }
      if (x == x0 || x == x1 || y == y0 || y == y1) ++b.touches;
      const int nx[4] = {x - 1, x + 1, x, x};
      const int ny[4] = {y, y, y - 1, y + 1};
      for (int k = 0; k < 4; ++k) {
        if (nx[k] < x0 || nx[k] > x1 || ny[k] < y0 || ny[k] > y1) continue;
        const int j = (ny[k] - y0) * w + (nx[k] - x0);
        if (visited_[j] != 0) continue;
        visited_[j] = 1;
        if (light(at(nx[k], ny[k])) >= level) {
          stack_.push_back(j);
        } else {
          visited_[j] = 2;
        }
      }
    }
  }

  static double median(std::vector<int>& v) {
    if (v.empty()) return 0.0;
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
  }

  // Boosted-stump score over the features (fitted on rendered tuning sets; DETECTOR.md).
  double score(const SpotFeatures& f) const {
    if (f.radius_px > p_.max_radius_px || f.radius_px < p_.min_radius_px) return 0.0;
    const std::array<double, kClassicalFeatureCount> x = featureVector(f);
    double z = p_.model_bias;
    for (const ScoreStump& st : p_.model) z += x[st.feature] < st.threshold ? st.below : st.above;
    return 1.0 / (1.0 + std::exp(-z));
  }

  ClassicalDetectorParams p_;
  cv::Mat half_, light_, chroma_, tophat_, chroma_tophat_, dilated_, chroma_max_, chroma_near_,
      red_saturated_, red_saturated_near_, kernel_, mask_, labels_, stats_, centroids_;
  std::vector<Seed> seeds_;
  std::vector<int> border_r_, border_white_, border_excess_, stack_;
  std::vector<std::uint8_t> visited_;
  std::vector<bool> from_chroma_;
  std::vector<SpotFeatures> features_;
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
