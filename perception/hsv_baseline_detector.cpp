// The plain baseline: one global HSV threshold around red, then the largest contour's centroid.
// It exists to show in benchmarks what the classical detector buys; it is not robust.

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <vector>

#include "perception/spot_detector.h"

namespace laserbt::perception {

namespace {

class HsvBaselineDetector final : public SpotDetector {
 public:
  explicit HsvBaselineDetector(const HsvBaselineParams& p) : p_(p) {}
  std::string name() const override { return "hsv_baseline"; }

  DetectStatus detect(const drivers::ColorImage& image,
                      std::vector<SpotCandidate>& candidates) override {
    candidates.clear();
    if (!image.wellFormed()) {
      return DetectStatus::kInvalidImage;
    }
    const cv::Mat bgr(image.height, image.width, CV_8UC3,
                      const_cast<std::uint8_t*>(image.bgr.data()));
    cv::cvtColor(bgr, hsv_, cv::COLOR_BGR2HSV);
    // Red wraps around hue 0: two bands.
    cv::inRange(hsv_, cv::Scalar(0, p_.min_saturation, p_.min_value),
                cv::Scalar(p_.hue_band, 255, 255), low_);
    cv::inRange(hsv_, cv::Scalar(180 - p_.hue_band, p_.min_saturation, p_.min_value),
                cv::Scalar(180, 255, 255), high_);
    cv::bitwise_or(low_, high_, mask_);
    contours_.clear();
    cv::findContours(mask_, contours_, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
    int best = -1;
    double best_area = 0.0;
    for (std::size_t i = 0; i < contours_.size(); ++i) {
      const double a = std::max(cv::contourArea(contours_[i]), 0.5);
      if (best < 0 || a > best_area) {
        best = static_cast<int>(i);
        best_area = a;
      }
    }
    if (best < 0) return DetectStatus::kOk;
    const cv::Moments m = cv::moments(contours_[best]);
    Eigen::Vector2d c;
    if (m.m00 > 0.0) {
      c = {m.m10 / m.m00, m.m01 / m.m00};
    } else {
      const cv::Rect r = cv::boundingRect(contours_[best]);
      c = {r.x + 0.5 * (r.width - 1), r.y + 0.5 * (r.height - 1)};
    }
    candidates.push_back({c, 1.0, std::sqrt(best_area / M_PI)});
    return DetectStatus::kOk;
  }

 private:
  HsvBaselineParams p_;
  cv::Mat hsv_, low_, high_, mask_;
  std::vector<std::vector<cv::Point>> contours_;
};

}  // namespace

std::unique_ptr<SpotDetector> makeHsvBaselineDetector(const HsvBaselineParams& params) {
  return std::make_unique<HsvBaselineDetector>(params);
}

}  // namespace laserbt::perception
