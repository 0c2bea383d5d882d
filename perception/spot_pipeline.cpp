#include "perception/spot_pipeline.h"

#include <stdexcept>
#include <string>

namespace laserbt::perception {

SpotObservation freshObservation(const SpotObservation& obs, Timestamp now, Duration max_age) {
  if (now - obs.stamp <= max_age) return obs;
  SpotObservation stale = obs;
  stale.present = false;
  stale.status = SpotStatus::kStale;
  return stale;
}

SpotPipeline::SpotPipeline(std::unique_ptr<SpotDetector> detector,
                           const Eigen::Isometry3d& X_BaseCamera, const SpotPipelineParams& params)
    : detector_(std::move(detector)),
      X_BaseCamera_(X_BaseCamera),
      params_(params),
      gate_(params.gate),
      smoother_(params.smoother) {
  if (!detector_) throw std::invalid_argument("SpotPipeline: detector is null");
  if (!(params.max_age_s > 0.0)) {
    throw std::invalid_argument("SpotPipeline: max_age_s must be > 0, got " +
                                std::to_string(params.max_age_s));
  }
  latest_.status = SpotStatus::kStale;  // nothing seen yet: never a spot
  candidates_.reserve(16);
}

void SpotPipeline::reset() {
  gate_.reset();
  smoother_.reset();
  candidates_.clear();
  latest_ = SpotObservation{};
  latest_.status = SpotStatus::kStale;
  any_frame_ = false;
}

const SpotObservation& SpotPipeline::process(const drivers::RgbdFrame& frame) {
  if (any_frame_ && (frame.sequence == latest_.sequence || frame.stamp <= latest_.stamp)) {
    return latest_;  // frozen or out-of-order frame: keep the old stamp so it ages
  }
  any_frame_ = true;
  SpotObservation obs;
  obs.stamp = frame.stamp;
  obs.sequence = frame.sequence;
  obs.status = SpotStatus::kNoSpot;
  if (detector_->detect(frame.color, candidates_) != DetectStatus::kOk) candidates_.clear();
  const std::optional<SpotCandidate> spot = gate_.update(candidates_);
  if (!spot) {
    smoother_.reset();  // re-acquisition starts from the new point, never glides
    latest_ = obs;
    return latest_;
  }
  obs.pixel = spot->pixel;
  obs.confidence = spot->confidence;
  Eigen::Vector3d point_base;
  if (!pixelToBasePoint(frame.depth, frame.intrinsics, X_BaseCamera_, spot->pixel, point_base,
                        params_.depth)) {
    obs.status = SpotStatus::kNoDepth;
    latest_ = obs;
    return latest_;
  }
  obs.point = smoother_.update(point_base, frame.stamp);
  obs.status = SpotStatus::kPresent;
  obs.present = true;
  latest_ = obs;
  return latest_;
}

SpotObservation SpotPipeline::latest(Timestamp now) const {
  return freshObservation(latest_, now, fromSeconds(params_.max_age_s));
}

}  // namespace laserbt::perception
