#include "drivers/recording.h"

#include <algorithm>
#include <stdexcept>
#include <thread>
#include <utility>

namespace laserbt::drivers {

ReplayCamera::ReplayCamera(const std::filesystem::path& dir, const Clock& clock,
                           const ReplayParams& params)
    : ReplayCamera(Recording::open(dir), clock, params) {}

ReplayCamera::ReplayCamera(Recording recording, const Clock& clock, const ReplayParams& params)
    : recording_(std::move(recording)), clock_(clock), params_(params) {
  if (recording_.frameCount() == 0) {
    throw std::runtime_error("recording '" + recording_.directory().string() + "' holds no frames");
  }
  if (params.poll_period <= Duration{0}) {
    throw std::invalid_argument("poll_period must be > 0, got " +
                                std::to_string(params.poll_period.count()) + " ns");
  }
  const FrameMetadata& first = recording_.frame(0);
  const FrameMetadata& last = recording_.frame(recording_.frameCount() - 1);
  info_.name = "replay:" + recording_.directory().string();
  info_.intrinsics = first.intrinsics;
  info_.has_depth = !first.depth_file.empty();
  const double span = toSeconds(last.stamp - first.stamp);
  info_.frame_rate_hz =
      recording_.frameCount() > 1 && span > 0.0 ? (recording_.frameCount() - 1) / span : 30.0;
  start_ = clock_.now();
}

// The newest frame not yet handed out whose recorded offset has elapsed on the clock.
std::optional<std::size_t> ReplayCamera::dueFrame(Timestamp now) const {
  if (next_ >= recording_.frameCount()) return std::nullopt;
  if (params_.pace == ReplayPace::kAsFastAsPossible) return next_;
  const Duration elapsed = now - start_;
  const Timestamp first = recording_.frame(0).stamp;
  std::optional<std::size_t> due;
  for (std::size_t i = next_; i < recording_.frameCount(); ++i) {
    if (recording_.frame(i).stamp - first > elapsed) break;
    due = i;
  }
  return due;
}

std::optional<RgbdFrame> ReplayCamera::grab(Duration timeout) {
  last_error_.clear();
  const Timestamp deadline = clock_.now() + std::max(timeout, Duration{0});
  std::optional<std::size_t> due = dueFrame(clock_.now());
  while (!due && params_.wait && params_.pace == ReplayPace::kRecorded && !finished() &&
         clock_.now() < deadline) {
    std::this_thread::sleep_for(params_.poll_period);
    due = dueFrame(clock_.now());
  }
  if (!due) return std::nullopt;
  next_ = *due + 1;  // frames before it are skipped, as a live camera drops them
  RgbdFrame frame;
  if (RecordResult r = recording_.loadFrame(*due, frame); !r.ok()) {
    last_error_ = r.message;
    return std::nullopt;
  }
  if (params_.pace == ReplayPace::kRecorded) {
    frame.stamp = start_ + (frame.stamp - recording_.frame(0).stamp);
  }
  return frame;
}

}  // namespace laserbt::drivers
