#include "perception/temporal_gate.h"

#include <stdexcept>
#include <string>
#include <utility>

namespace laserbt::perception {

TemporalGate::TemporalGate(const TemporalGateParams& params) : params_(params) {
  if (params.confirm_frames < 1) {
    throw std::invalid_argument("TemporalGate: confirm_frames must be >= 1, got " +
                                std::to_string(params.confirm_frames));
  }
  if (params.max_missed_frames < 0) {
    throw std::invalid_argument("TemporalGate: max_missed_frames must be >= 0, got " +
                                std::to_string(params.max_missed_frames));
  }
  if (params.takeover_missed_frames < 1 ||
      params.takeover_missed_frames > params.max_missed_frames + 1) {
    throw std::invalid_argument(
        "TemporalGate: takeover_missed_frames must be in 1..max_missed_frames + 1, got " +
        std::to_string(params.takeover_missed_frames));
  }
  if (!(params.gate_radius_px > 0.0)) {
    throw std::invalid_argument("TemporalGate: gate_radius_px must be > 0, got " +
                                std::to_string(params.gate_radius_px));
  }
}

void TemporalGate::reset() {
  track_.reset();
  tentative_.reset();
  rivalled_ = false;
}

const SpotCandidate* TemporalGate::nearest(const std::vector<SpotCandidate>& candidates,
                                           const Eigen::Vector2d& pixel,
                                           const SpotCandidate* exclude) const {
  // Candidates come best first: the first one inside the gate is the most confident there.
  const double r2 = params_.gate_radius_px * params_.gate_radius_px;
  for (const SpotCandidate& c : candidates) {
    if (&c == exclude || c.confidence < params_.min_confidence) continue;
    if ((c.pixel - pixel).squaredNorm() <= r2) return &c;
  }
  return nullptr;
}

std::optional<SpotCandidate> TemporalGate::takeRival() {
  if (!rivalled_) return std::nullopt;
  std::swap(track_, tentative_);
  track_->missed = 0;
  track_->id = ++tracks_confirmed_;
  tentative_->id = 0;
  return track_->last;
}

std::optional<SpotCandidate> TemporalGate::update(const std::vector<SpotCandidate>& candidates) {
  const SpotCandidate* continuing = nullptr;
  if (track_) continuing = nearest(candidates, track_->last.pixel, nullptr);

  // The tentative track is fed by candidates outside the confirmed track's gate only.
  const double r2 = params_.gate_radius_px * params_.gate_radius_px;
  auto outside_track = [&](const SpotCandidate& c) {
    return !track_ || (c.pixel - track_->last.pixel).squaredNorm() > r2;
  };
  const SpotCandidate* other = nullptr;
  for (const SpotCandidate& c : candidates) {
    if (c.confidence < params_.min_confidence || !outside_track(c)) continue;
    if (tentative_ && (c.pixel - tentative_->last.pixel).squaredNorm() > r2) continue;
    other = &c;
    break;
  }
  if (other == nullptr && tentative_) {
    tentative_.reset();  // the tentative track broke: start again from the best outsider
    for (const SpotCandidate& c : candidates) {
      if (c.confidence >= params_.min_confidence && outside_track(c)) {
        other = &c;
        break;
      }
    }
  }
  if (other != nullptr) {
    if (!tentative_) tentative_ = Track{*other, 0, 0};
    tentative_->last = *other;
    ++tentative_->hits;
  }

  rivalled_ = false;
  if (track_ && continuing != nullptr) {
    // A live, continued track wins over any newcomer; a confirmed one fed in this frame too
    // means two spots are in view.
    rivalled_ = other != nullptr && tentative_->hits >= params_.confirm_frames;
    track_->last = *continuing;
    track_->missed = 0;
    ++track_->hits;
    return track_->last;
  }
  if (track_) ++track_->missed;
  if (tentative_ && tentative_->hits >= params_.confirm_frames &&
      (!track_ || track_->missed >= params_.takeover_missed_frames)) {
    track_ = tentative_;
    track_->missed = 0;
    track_->id = ++tracks_confirmed_;
    tentative_.reset();
    return track_->last;
  }
  if (track_ && track_->missed > params_.max_missed_frames) track_.reset();
  return std::nullopt;
}

}  // namespace laserbt::perception
