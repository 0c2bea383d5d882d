#include "perception/spot_pipeline.h"

#include <cmath>
#include <optional>
#include <stdexcept>
#include <string>

namespace laserbt::perception {

namespace {
/// A track whose pixel went this far from where it was first reported is the user's pointer
/// (a light does not move), and a new track this close to where the user's was last reported
/// is the user's again [px].
constexpr double kPointerMovedPx = 6.0;
/// Two candidates at least this far apart are two spots, not one seen twice [px].
constexpr double kSplitMinPx = 8.0;
/// A part of a split beam inside the track's gate counts once a candidate of the frame before
/// lay within this of it (a one-frame glint does not) [px].
constexpr double kSplitConfirmPx = 4.0;
}  // namespace

SpotObservation freshObservation(const SpotObservation& obs, Timestamp now, Duration max_age) {
  if (now - obs.stamp <= max_age && !stampAhead(obs.stamp, now)) return obs;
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
      steady_(params.steady),
      gate_(params.gate),
      smoother_(params.smoother) {
  if (!detector_) throw std::invalid_argument("SpotPipeline: detector is null");
  if (!(params.max_age_s > 0.0)) {
    throw std::invalid_argument("SpotPipeline: max_age_s must be > 0, got " +
                                std::to_string(params.max_age_s));
  }
  if (!(params.surface_jump_px >= 0.0) || params.surface_change_frames < 1) {
    throw std::invalid_argument(
        "SpotPipeline: surface_jump_px must be >= 0 and surface_change_frames >= 1, got " +
        std::to_string(params.surface_jump_px) + " and " +
        std::to_string(params.surface_change_frames));
  }
  if (!(params.split_rise_m >= 0.0)) {
    throw std::invalid_argument("SpotPipeline: split_rise_m must be >= 0, got " +
                                std::to_string(params.split_rise_m));
  }
  if (!params.up.allFinite() || !(params.up.norm() > 0.0)) {
    throw std::invalid_argument("SpotPipeline: up must be a finite direction, not (" +
                                std::to_string(params.up.x()) + ", " +
                                std::to_string(params.up.y()) + ", " +
                                std::to_string(params.up.z()) + ")");
  }
  params_.up.normalize();
  latest_.status = SpotStatus::kStale;  // nothing seen yet: never a spot
  candidates_.reserve(16);
  previous_pixels_.reserve(16);
}

void SpotPipeline::reset() {
  detector_->reset();
  steady_.reset();
  gate_.reset();
  smoother_.reset();
  candidates_.clear();
  latest_ = SpotObservation{};
  latest_.status = SpotStatus::kStale;
  latest_.retractions = retractions_;  // a running count: never goes back
  any_frame_ = false;
  surface_depth_m_ = 0.0;
  surface_track_ = 0;
  retracted_track_ = 0;
  record_track_ = 0;
  record_users_ = false;
  users_pixel_.reset();
  previous_pixels_.clear();
  reported_pixel_.reset();
  split_ = false;
  surface_change_run_ = 0;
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
  const std::optional<Eigen::Vector2d> followed = gate_.trackPixel();
  steady_.filter(frame.color, frame.stamp, candidates_);
  if (followed && !record_users_ && gate_.trackId() != retracted_track_) {
    for (const Eigen::Vector2d& light : steady_.removedPixels()) {
      if ((light - *followed).norm() <= params_.steady.match_px) {
        // The track was on what the filter now knows is a steady light; once per track (it
        // lives on through its tolerated dropouts, beside the light still dropped).
        ++retractions_;
        retracted_track_ = gate_.trackId();
        break;
      }
    }
  }
  obs.retractions = retractions_;
  std::optional<SpotCandidate> spot = gate_.update(candidates_);
  bool took_rival = false;
  if (spot && params_.split_rise_m > 0.0 && gate_.rivalled() &&
      rivalIsHigher(frame, *spot, *gate_.rival())) {
    spot = gate_.takeRival();
    took_rival = true;
    smoother_.reset();  // the other part is a new spot: no gliding over from the part behind
  }
  bool split = false;
  if (spot && !took_rival && params_.split_rise_m > 0.0) {
    // Two parts of a split beam closer than the gate radius are both in the track's gate; the
    // gate continued with the more confident one.
    const SpotCandidate* part = splitPartInGate(*spot);
    split = part != nullptr;
    if (split && rivalIsHigher(frame, *spot, *part)) {
      spot = *part;
      gate_.moveTrack(*spot);
    }
  }
  if (spot && (split || split_) && reported_pixel_ &&
      (spot->pixel - *reported_pixel_).norm() > kSplitMinPx) {
    smoother_.reset();  // from one part of a split to the other: a jump, not a glide
  }
  split_ = split;
  previous_pixels_.clear();
  for (const SpotCandidate& c : candidates_) previous_pixels_.push_back(c.pixel);
  reported_pixel_.reset();
  if (spot) {
    reported_pixel_ = spot->pixel;
    recordTrack(*spot, frame.stamp, took_rival);
  }
  if (!spot) {
    smoother_.reset();  // re-acquisition starts from the new point, never glides
    if (!gate_.tracking()) {
      // The track is gone; while it survives a short dropout, its surface is kept.
      surface_depth_m_ = 0.0;
      surface_change_run_ = 0;
    }
    latest_ = obs;
    return latest_;
  }
  obs.pixel = spot->pixel;
  obs.confidence = spot->confidence;
  // The surface the spot was on a frame ago settles which side of an outline it is on when
  // the depth hole at the spot straddles the outline (pixel_to_point.h, step 2).
  // Another track (the gate says so, even one confirmed next to the last) forgets it, and so
  // does a jump beyond the gate (a track that moved on through frames without depth).
  const double moved_px = (spot->pixel - surface_pixel_).norm();
  if (gate_.trackId() != surface_track_ || moved_px > params_.gate.gate_radius_px) {
    surface_depth_m_ = 0.0;
  }
  const PointResult r =
      pixelToPoint(frame.depth, frame.intrinsics, spot->pixel, params_.depth, surface_depth_m_);
  const bool left_surface =
      r.status == PointStatus::kOk && surface_depth_m_ > 0.0 &&
      moved_px <= params_.surface_jump_px &&
      std::abs(r.point_camera.z() - surface_depth_m_) > params_.depth.max_deviation_m;
  surface_change_run_ = left_surface ? surface_change_run_ + 1 : 0;
  if (r.status != PointStatus::kOk ||
      (left_surface && surface_change_run_ < params_.surface_change_frames)) {
    obs.status = SpotStatus::kNoDepth;
    latest_ = obs;
    return latest_;
  }
  surface_change_run_ = 0;
  surface_depth_m_ = r.point_camera.z();
  surface_pixel_ = spot->pixel;
  surface_track_ = gate_.trackId();
  obs.point = smoother_.update(X_BaseCamera_ * r.point_camera, frame.stamp);
  obs.status = SpotStatus::kPresent;
  obs.present = true;
  latest_ = obs;
  return latest_;
}

const SpotCandidate* SpotPipeline::splitPartInGate(const SpotCandidate& spot) const {
  const double gate = params_.gate.gate_radius_px;
  for (const SpotCandidate& c : candidates_) {  // best first
    if (c.confidence < params_.gate.min_confidence) continue;
    const double apart = (c.pixel - spot.pixel).norm();
    if (apart < kSplitMinPx || apart > gate) continue;
    for (const Eigen::Vector2d& p : previous_pixels_) {
      if ((p - c.pixel).norm() <= kSplitConfirmPx) return &c;
    }
  }
  return nullptr;
}

void SpotPipeline::recordTrack(const SpotCandidate& spot, Timestamp stamp, bool took_rival) {
  if (gate_.trackId() != record_track_) {
    // A new track. It took over the user's split beam (and is the user's if the track before
    // was), or it may be the user's resting spot found again after the filter dropped it.
    const bool resumes = users_pixel_ && (spot.pixel - *users_pixel_).norm() <= kPointerMovedPx &&
                         stamp - users_stamp_ <= fromSeconds(params_.steady.forget_s);
    record_users_ = took_rival ? record_users_ : resumes;
    record_track_ = gate_.trackId();
    record_origin_ = spot.pixel;
  }
  if ((spot.pixel - record_origin_).norm() > kPointerMovedPx) record_users_ = true;  // it moved
  if (record_users_) {
    users_pixel_ = spot.pixel;
    users_stamp_ = stamp;
  }
}

bool SpotPipeline::rivalIsHigher(const drivers::RgbdFrame& frame, const SpotCandidate& spot,
                                 const SpotCandidate& rival) const {
  Eigen::Vector3d a, b;
  return pixelToBasePoint(frame.depth, frame.intrinsics, X_BaseCamera_, spot.pixel, a,
                          params_.depth) &&
         pixelToBasePoint(frame.depth, frame.intrinsics, X_BaseCamera_, rival.pixel, b,
                          params_.depth) &&
         (b - a).dot(params_.up) > params_.split_rise_m;
}

SpotObservation SpotPipeline::latest(Timestamp now) const {
  return freshObservation(latest_, now, fromSeconds(params_.max_age_s));
}

}  // namespace laserbt::perception
