#include "perception/motion_cue.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

namespace laserbt::perception {

namespace {

constexpr int kMinSide = 32;  // smaller images are not searched
// Every 11th pixel of every 4th row feeds the medians (about 1 700 at 640x480).
constexpr int kSampleStride = 11;
constexpr int kSampleRows = 4;

void check(bool ok, const std::string& what, double value) {
  if (ok) return;
  std::ostringstream s;
  s << "motion cue: " << what << ", got " << value;
  throw std::invalid_argument(s.str());
}

// Median of `v` (reordered); v is not empty.
float median(std::vector<float>& v) {
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

}  // namespace

struct MotionCue::Buffers {
  // The background starts again from this frame's planes.
  void restart() {
    red.copyTo(bg_red);
    rest.copyTo(bg_rest);
  }
  // The pixels of `m` that feed the medians.
  void takeSample(const cv::Mat& m) {
    sample.clear();
    for (int y = 0; y < m.rows; y += kSampleRows) {
      const float* row = m.ptr<float>(y);
      for (int x = (y / kSampleRows) % kSampleStride; x < m.cols; x += kSampleStride) {
        sample.push_back(row[x]);
      }
    }
  }

  cv::Mat half;                    // CV_8UC3, the 2x2 block means
  std::vector<cv::Mat> planes{3};  // their channels
  cv::Mat red, rest;               // CV_32F, this frame's R and max(G, B) at half resolution
  cv::Mat bg_red, bg_rest;         // their backgrounds
  cv::Mat d_red, d_rest, diff, near, wide, compact;
  cv::Mat held;   // CV_8U, 255 where light was added enough to hold the background
  cv::Mat rate;   // CV_32F, the background's update rate per pixel
  cv::Mat above;  // CV_8U, 255 where the compact change reaches the peak level
  std::vector<cv::Point> above_points;
  std::vector<float> sample;
  struct Peak {
    int x, y;
    float value;
  };
  std::vector<Peak> peaks;
  std::vector<cv::Point> kept;  // half-resolution pixels of the peaks reported
  int width = 0, height = 0;    // of the full-resolution image
};

MotionCue::MotionCue(const MotionCueParams& params) : p_(params), b_(std::make_unique<Buffers>()) {
  check(p_.learn_rate > 0.0 && p_.learn_rate <= 1.0, "learn_rate must be in (0, 1]", p_.learn_rate);
  check(p_.hold_rate >= 0.0 && p_.hold_rate <= p_.learn_rate,
        "hold_rate must be in [0, learn_rate]", p_.hold_rate);
  check(p_.min_snr > 0.0, "min_snr must be > 0", p_.min_snr);
  check(p_.hold_snr > 0.0, "hold_snr must be > 0", p_.hold_snr);
  check(p_.max_peaks >= 0, "max_peaks must be >= 0", p_.max_peaks);
  check(p_.suppress_radius_px >= 1, "suppress_radius_px must be >= 1", p_.suppress_radius_px);
  check(p_.scene_change_level > 0.0, "scene_change_level must be > 0", p_.scene_change_level);
  check(p_.scene_change_share > 0.0 && p_.scene_change_share <= 1.0,
        "scene_change_share must be in (0, 1]", p_.scene_change_share);
  check(p_.scene_change_clear_level > 0.0, "scene_change_clear_level must be > 0",
        p_.scene_change_clear_level);
  check(p_.max_darkening >= 0.0, "max_darkening must be >= 0", p_.max_darkening);
  check(p_.warmup_frames >= 1, "warmup_frames must be >= 1", p_.warmup_frames);
}

MotionCue::~MotionCue() = default;
MotionCue::MotionCue(MotionCue&&) noexcept = default;
MotionCue& MotionCue::operator=(MotionCue&&) noexcept = default;

void MotionCue::reset() {
  frames_ = 0;
  b_->width = b_->height = 0;
}

void MotionCue::observe(const drivers::ColorImage& image, std::vector<MotionPeak>& peaks) {
  peaks.clear();
  Buffers& b = *b_;
  if (!image.wellFormed() || image.width < kMinSide || image.height < kMinSide) {
    reset();
    return;
  }
  // R and max(G, B) of the 2x2 block means; an odd last row or column is left out.
  const int hw = image.width / 2, hh = image.height / 2;
  const cv::Mat full(image.height, image.width, CV_8UC3,
                     const_cast<std::uint8_t*>(image.bgr.data()));
  cv::resize(full(cv::Rect(0, 0, 2 * hw, 2 * hh)), b.half, cv::Size(hw, hh), 0.0, 0.0,
             cv::INTER_AREA);
  cv::split(b.half, b.planes);
  b.planes[2].convertTo(b.red, CV_32F);
  cv::max(b.planes[0], b.planes[1], b.planes[0]);
  b.planes[0].convertTo(b.rest, CV_32F);
  const bool same_stream = frames_ > 0 && b.width == image.width && b.height == image.height;
  // Did the image change at once (a new scene, a moved camera, an exposure step)? Either
  // the typical pixel changed, or a large share of them changed clearly.
  bool restart = !same_stream;
  if (same_stream) {
    cv::subtract(b.red, b.bg_red, b.d_red);
    cv::subtract(b.rest, b.bg_rest, b.d_rest);
    cv::scaleAdd(b.d_rest, 0.5, b.d_red, b.diff);  // the change of s = R + max(G, B) / 2
    b.takeSample(b.diff);
    const float clear_level = static_cast<float>(p_.scene_change_clear_level);
    for (float& v : b.sample) v = std::abs(v);
    const auto clear_changes =
        std::count_if(b.sample.begin(), b.sample.end(), [&](float a) { return a > clear_level; });
    const double clear_share =
        static_cast<double>(clear_changes) / static_cast<double>(b.sample.size());
    restart = median(b.sample) > p_.scene_change_level || clear_share > p_.scene_change_share;
  }
  if (restart) {
    b.restart();
    b.width = image.width;
    b.height = image.height;
    frames_ = 1;
    ++restarts_;
    return;
  }
  ++frames_;

  // Compact change in noise units.
  cv::blur(b.diff, b.near, cv::Size(3, 3), cv::Point(-1, -1), cv::BORDER_REPLICATE);
  cv::blur(b.diff, b.wide, cv::Size(9, 9), cv::Point(-1, -1), cv::BORDER_REPLICATE);
  cv::subtract(b.near, b.wide, b.compact);
  b.takeSample(b.compact);
  const float centre = median(b.sample);
  for (float& v : b.sample) v = std::abs(v - centre);
  // The floor keeps a noiseless (synthetic) image from making every rounding step a peak.
  const float sigma = std::max(1.4826f * median(b.sample), 0.05f);

  // Peaks: local maxima (3x3, ties to the first in row order) of at least min_snr units.
  const float peak_level = centre + static_cast<float>(p_.min_snr) * sigma;
  b.peaks.clear();
  if (frames_ > p_.warmup_frames && p_.max_peaks > 0) {
    // The pixels above the level are few: find them with one vectorised pass.
    cv::compare(b.compact, peak_level, b.above, cv::CMP_GE);
    cv::findNonZero(b.above, b.above_points);
    for (const cv::Point& pt : b.above_points) {
      const int x = pt.x, y = pt.y;
      if (x < 1 || y < 1 || x + 1 >= hw || y + 1 >= hh) continue;
      const float* up = b.compact.ptr<float>(y - 1);
      const float* row = b.compact.ptr<float>(y);
      const float* down = b.compact.ptr<float>(y + 1);
      const float v = row[x];
      if (v <= up[x - 1] || v <= up[x] || v <= up[x + 1] || v <= row[x - 1]) continue;
      if (v < row[x + 1] || v < down[x - 1] || v < down[x] || v < down[x + 1]) continue;
      b.peaks.push_back({x, y, v});
    }
    std::stable_sort(
        b.peaks.begin(), b.peaks.end(),
        [](const Buffers::Peak& a, const Buffers::Peak& c) { return a.value > c.value; });
    b.kept.clear();
    for (const Buffers::Peak& q : b.peaks) {
      if (static_cast<int>(peaks.size()) >= p_.max_peaks) break;
      const bool near_one = std::any_of(b.kept.begin(), b.kept.end(), [&](const cv::Point& k) {
        return std::abs(k.x - q.x) <= p_.suppress_radius_px &&
               std::abs(k.y - q.y) <= p_.suppress_radius_px;
      });
      if (near_one) continue;
      // Sub-pixel centre: the positive part of the 3x3 neighbourhood's weights.
      double wsum = 0.0, sx = 0.0, sy = 0.0;
      for (int dy = -1; dy <= 1; ++dy) {
        const float* r = b.compact.ptr<float>(q.y + dy);
        for (int dx = -1; dx <= 1; ++dx) {
          const double w = std::max(0.0, static_cast<double>(r[q.x + dx] - centre));
          wsum += w;
          sx += w * dx;
          sy += w * dy;
        }
      }
      const double hx = q.x + (wsum > 0.0 ? sx / wsum : 0.0);
      const double hy = q.y + (wsum > 0.0 ? sy / wsum : 0.0);
      // Half-resolution pixel i covers full-resolution pixels 2i and 2i + 1.
      MotionPeak peak;
      peak.pixel = Eigen::Vector2d(2.0 * hx + 0.5, 2.0 * hy + 0.5);
      peak.snr = static_cast<double>((q.value - centre) / sigma);
      // What kind of change: the 3x3 means of the R and max(G, B) changes at the peak, and the
      // deepest darkening (3x3 means) within 3 half-res px of it, in noise units.
      double red = 0.0, rest = 0.0;
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          red += b.d_red.at<float>(q.y + dy, q.x + dx);
          rest += b.d_rest.at<float>(q.y + dy, q.x + dx);
        }
      }
      peak.red_rise = red / 9.0;
      peak.rest_rise = rest / 9.0;
      float darkest = 0.0f;
      for (int y = std::max(0, q.y - 3); y <= std::min(hh - 1, q.y + 3); ++y) {
        const float* n = b.near.ptr<float>(y);
        for (int x = std::max(0, q.x - 3); x <= std::min(hw - 1, q.x + 3); ++x) {
          darkest = std::min(darkest, n[x]);
        }
      }
      peak.darkening = static_cast<double>(-darkest / sigma);
      if (!peak.pointerLike(p_.max_darkening)) continue;
      peaks.push_back(peak);
      b.kept.emplace_back(q.x, q.y);
    }
  }

  // Learn: fast where nothing changed, slowly where light was added (and 2 px around it). Where
  // light went away (the spot left, an object was taken) the background follows quickly.
  cv::compare(b.near, static_cast<float>(p_.hold_snr) * sigma, b.held, cv::CMP_GT);
  cv::dilate(b.held, b.held, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(5, 5)));
  // rate = learn_rate, or hold_rate where held (255).
  b.held.convertTo(b.rate, CV_32F, (p_.hold_rate - p_.learn_rate) / 255.0, p_.learn_rate);
  for (int y = 0; y < hh; ++y) {
    float* bg_red = b.bg_red.ptr<float>(y);
    float* bg_rest = b.bg_rest.ptr<float>(y);
    const float* d_red = b.d_red.ptr<float>(y);
    const float* d_rest = b.d_rest.ptr<float>(y);
    const float* rate = b.rate.ptr<float>(y);
    for (int x = 0; x < hw; ++x) {
      bg_red[x] += rate[x] * d_red[x];
      bg_rest[x] += rate[x] * d_rest[x];
    }
  }
}

}  // namespace laserbt::perception
