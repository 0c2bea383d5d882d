#pragma once
// The per-frame spot path: detect -> temporal gate -> pixel to point (robust depth) ->
// base frame -> smoothing, with freshness by frame acquisition stamp.

#include <Eigen/Geometry>

#include <memory>
#include <vector>

#include "core/clock.h"
#include "drivers/types.h"
#include "perception/pixel_to_point.h"
#include "perception/spot_detector.h"
#include "perception/spot_observation.h"
#include "perception/spot_smoother.h"
#include "perception/temporal_gate.h"

namespace laserbt::perception {

struct SpotPipelineParams {
  TemporalGateParams gate;
  DepthWindowParams depth;
  SmootherParams smoother;
  /// An observation whose frame was acquired longer ago than this is "no spot" (kStale) [s].
  double max_age_s = 0.2;
};

/// Returns `obs` unchanged when its frame is at most max_age old at `now`, otherwise a
/// "no spot" observation with status kStale (pixel, stamp and sequence kept for diagnostics).
SpotObservation freshObservation(const SpotObservation& obs, Timestamp now, Duration max_age);

class SpotPipeline {
 public:
  /// X_BaseCamera: pose of the camera optical frame in base_link (from calibration).
  /// Throws std::invalid_argument for a null detector or max_age_s <= 0 (and what the
  /// gate and smoother throw for their parameters).
  SpotPipeline(std::unique_ptr<SpotDetector> detector, const Eigen::Isometry3d& X_BaseCamera,
               const SpotPipelineParams& params = {});

  /// Processes a new frame. A frame that repeats the last sequence number or is not newer
  /// than the last processed stamp (a frozen camera) is not processed again: the previous
  /// observation is kept with its old stamp, so it goes stale. Returns the newest observation.
  const SpotObservation& process(const drivers::RgbdFrame& frame);

  /// The newest observation as seen at `now`: "no spot" (kStale) once older than max_age.
  SpotObservation latest(Timestamp now) const;

  /// Candidates of the last processed frame (best first), for logging and benchmarks.
  const std::vector<SpotCandidate>& candidates() const { return candidates_; }
  void setCameraPose(const Eigen::Isometry3d& X_BaseCamera) { X_BaseCamera_ = X_BaseCamera; }
  void reset();

 private:
  std::unique_ptr<SpotDetector> detector_;
  Eigen::Isometry3d X_BaseCamera_;
  SpotPipelineParams params_;
  TemporalGate gate_;
  SpotSmoother smoother_;
  std::vector<SpotCandidate> candidates_;
  SpotObservation latest_;
  bool any_frame_ = false;
};

}  // namespace laserbt::perception
