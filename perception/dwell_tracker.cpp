#include "perception/dwell_tracker.h"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace laserbt::perception {

DwellTracker::DwellTracker(const DwellParams& params) : params_(params) {
  if (!(params.radius_m > 0.0)) {
    throw std::invalid_argument("DwellTracker: radius_m must be > 0, got " +
                                std::to_string(params.radius_m));
  }
  if (!(params.dwell_time_s > 0.0)) {
    throw std::invalid_argument("DwellTracker: dwell_time_s must be > 0, got " +
                                std::to_string(params.dwell_time_s));
  }
  if (!(params.max_dropout_s >= 0.0)) {
    throw std::invalid_argument("DwellTracker: max_dropout_s must be >= 0, got " +
                                std::to_string(params.max_dropout_s));
  }
}

void DwellTracker::reset() {
  state_ = DwellState{};
  sum_.setZero();
  count_ = 0;
  forgetExcursion();
  previous_point_.reset();
  back_at_previous_.reset();
}

void DwellTracker::forgetExcursion() {
  excursion_sum_.setZero();
  excursion_count_ = 0;
}

const DwellState& DwellTracker::update(const SpotObservation& obs, Timestamp now) {
  now = std::max(now, last_now_);
  last_now_ = now;
  if (obs.retractions != retractions_) {
    retractions_ = obs.retractions;
    reset();  // what the dwell held was a steady light
  }
  const bool overdue = toSeconds(now - last_seen_) > params_.max_dropout_s;
  if (obs.present) {
    if (!state_.dwelling) {
      reset();
      state_.dwelling = true;
      start_ = now;
    }
    if ((obs.point - state_.point).norm() <= params_.radius_m || count_ == 0) {
      sum_ += obs.point;
      ++count_;
      state_.point = sum_ / static_cast<double>(count_);
      last_seen_ = now;
      forgetExcursion();  // back in time
    } else {
      const bool continues =
          excursion_count_ > 0 &&
          (obs.point - excursion_sum_ / static_cast<double>(excursion_count_)).norm() <=
              params_.radius_m;
      if (!continues) {
        forgetExcursion();
        excursion_start_ = now;
      }
      excursion_sum_ += obs.point;
      ++excursion_count_;
      if (previous_point_ && (obs.point - *previous_point_).norm() <= params_.radius_m) {
        back_at_previous_ = now;  // back where the dwell before this one was
      }
      if (overdue) {
        // Away for longer than a tolerated dropout: the excursion is the dwell now, and the
        // dwell it replaces is remembered.
        previous_point_ = state_.point;
        back_at_previous_.reset();
        sum_ = excursion_sum_;
        count_ = excursion_count_;
        start_ = excursion_start_;
        state_.point = sum_ / static_cast<double>(count_);
        last_seen_ = now;
        forgetExcursion();
      }
    }
  } else if (state_.dwelling && overdue) {
    reset();
    return state_;
  }
  if (state_.dwelling) {
    state_.held_s = toSeconds(now - start_);
    // What counts is the time the spot was seen over: a dropout bridges a gap inside the
    // dwell, but the dwell completes only on a point seen dwell_time_s after its start.
    const double seen_s = toSeconds(last_seen_ - start_);
    state_.progress = std::clamp(seen_s / params_.dwell_time_s, 0.0, 1.0);
    // A spot that keeps going back to where the dwell before was (a beam slipping off an
    // edge to the table behind and back) completes neither: this dwell needs dwell_time_s
    // since the last return as well.
    const bool settled =
        !back_at_previous_ || toSeconds(now - *back_at_previous_) >= params_.dwell_time_s;
    state_.stable = seen_s >= params_.dwell_time_s && excursion_count_ == 0 && settled;
  }
  return state_;
}

KeyDwellTracker::KeyDwellTracker(const KeyDwellParams& params) : params_(params) {
  if (!(params.dwell_time_s > 0.0)) {
    throw std::invalid_argument("KeyDwellTracker: dwell_time_s must be > 0, got " +
                                std::to_string(params.dwell_time_s));
  }
  if (!(params.max_dropout_s >= 0.0)) {
    throw std::invalid_argument("KeyDwellTracker: max_dropout_s must be >= 0, got " +
                                std::to_string(params.max_dropout_s));
  }
}

void KeyDwellTracker::reset() {
  key_.clear();
  progress_ = 0.0;
}

std::optional<std::string> KeyDwellTracker::update(const std::optional<std::string>& key,
                                                   Timestamp now) {
  if (key && *key == key_) {
    last_seen_ = now;
  } else if (key_.empty() || toSeconds(now - last_seen_) > params_.max_dropout_s) {
    // No dwell, or the dwell's key has been missing too long: start over on what is seen now.
    reset();
    if (!key) return std::nullopt;
    key_ = *key;
    start_ = now;
    last_seen_ = now;
  }
  // As for DwellTracker: complete only once the key has been seen dwell_time_s after the start.
  const double seen_s = toSeconds(last_seen_ - start_);
  progress_ = std::clamp(seen_s / params_.dwell_time_s, 0.0, 1.0);
  if (seen_s >= params_.dwell_time_s) return key_;
  return std::nullopt;
}

}  // namespace laserbt::perception
