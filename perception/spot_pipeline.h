#pragma once
// The per-frame spot path: detect -> drop steady lights (steady_light_filter.h) -> temporal
// gate -> pixel to point (robust depth) -> base frame -> smoothing, with freshness by frame
// acquisition stamp.
//
// Depth follows the spot's surface from frame to frame: pixel to point is given the depth of
// the surface the spot was on in the last placed frame of the same track (kept through the
// gate's short dropouts; pixel_to_point.h, step 2), and a
// spot that stays within surface_jump_px of its last pixel but lands more than the depth
// window's max_deviation_m off that surface is "no depth" (kNoDepth) until the new depth has
// held surface_change_frames frames in a row. A hole wide enough to hide the spot's own
// surface then costs a frame or two of dropout (the dwell tolerates 0.5 s) instead of a
// 5 cm jump to the table behind an object, which restarted the dwell; a real change (the
// object taken away under a resting spot) is accepted three frames later.
//
// A beam split by an outline is followed on the part it met first. A beam that meets an
// object's outline lights the object and, past the outline, the surface behind and below
// it: two spots, 10-20 cm apart in 3D, both as bright as a spot. The gate keeps whichever
// part its track was on (temporal_gate.h, rule 5), and when that is the part behind, a dwell
// there sends the arm behind the object. A pointer worn on the head is above the table, so
// its beam comes down to what it lights: of the two parts, the one that stands higher in
// base_link (along `up`, +z by default) by more than split_rise_m is where the beam landed
// first, on the object the user aims at, and the rest of the light went past its edge. The pipeline gives the
// track to that part (TemporalGate::takeRival) and starts the smoothing afresh there. Parts
// closer than the gate's radius (a low object: 35 px apart for one 5 cm tall) are both in
// the track's gate, and the gate continues with whichever is more confident in the frame: of
// two candidates 8 px or more apart inside the gate, both seen in this frame and the one
// before, the pipeline follows the one that stands higher by split_rise_m
// (TemporalGate::moveTrack, the same track).
//
// A track that turns out to be a steady light is retracted. The steady-light filter knows a
// light only after steady_for_s, so a new LED that the detector accepts is followed and
// reported as the spot until then. When the filter drops the candidate the track was on
// (within the filter's match_px of the track's last pixel), the pipeline counts a retraction
// (SpotObservation::retractions), and every dwell restarts on it: the time held there was a
// light's. So a steady light can never hold a dwell for longer than steady_for_s, whatever
// the dwell's dropout tolerance bridges (perception/DETECTOR.md, "Steady lights").
// The user's own spot at rest can be still enough for the filter too, and retracting it
// would restart the user's dwell. So a track that is the user's is never retracted: one
// whose pixel went more than 6 px from where it was first reported (the pointer came there),
// one that starts within 6 px of where a user's track was last reported less than the
// filter's forget_s ago (the resting spot found again after a drop), and the part of a split
// beam that took over from a user's track. A light has none of these: it appears where it is
// and stays there.

#include <Eigen/Geometry>

#include <memory>
#include <optional>
#include <vector>

#include "core/clock.h"
#include "drivers/types.h"
#include "perception/pixel_to_point.h"
#include "perception/spot_detector.h"
#include "perception/spot_observation.h"
#include "perception/spot_smoother.h"
#include "perception/steady_light_filter.h"
#include "perception/temporal_gate.h"

namespace laserbt::perception {

struct SpotPipelineParams {
  SteadyLightParams steady;  ///< candidates on a steady light are dropped before the gate
  TemporalGateParams gate;
  DepthWindowParams depth;
  SmootherParams smoother;
  /// An observation whose frame was acquired longer ago than this is "no spot" (kStale) [s].
  double max_age_s = 0.2;
  /// A spot within this of its last placed pixel is on the same surface unless the new depth
  /// holds for surface_change_frames frames [px].
  double surface_jump_px = 3.0;
  int surface_change_frames = 3;  ///< >= 1; 1 accepts every depth at once
  /// Of two spots at once (TemporalGate::rivalled), the other one takes the track when its
  /// point lies this much higher in base_link than the track's [m]; 0 turns that off.
  double split_rise_m = 0.02;
  /// The direction in base_link that points up, against gravity, for split_rise_m: +z for an
  /// arm on a table or the floor; another direction for an arm on a wall or hung from above.
  /// Any length above 0 (it is normalised).
  Eigen::Vector3d up{0.0, 0.0, 1.0};
};

/// Returns `obs` unchanged when its frame is at most max_age old at `now`, otherwise a
/// "no spot" observation with status kStale (pixel, stamp and sequence kept for diagnostics).
/// A frame stamped more than kMaxStampLead after `now` is not believed either: kStale.
SpotObservation freshObservation(const SpotObservation& obs, Timestamp now, Duration max_age);

class SpotPipeline {
 public:
  /// X_BaseCamera: pose of the camera optical frame in base_link (from calibration).
  /// Throws std::invalid_argument for a null detector, max_age_s <= 0, surface_jump_px < 0,
  /// surface_change_frames < 1, split_rise_m < 0 or an `up` that is zero or not finite (and
  /// what the gate and smoother throw for their parameters).
  SpotPipeline(std::unique_ptr<SpotDetector> detector, const Eigen::Isometry3d& X_BaseCamera,
               const SpotPipelineParams& params = {});

  /// Processes a new frame. A frame that repeats the last sequence number or is not newer
  /// than the last processed stamp (a frozen camera) is not processed again: the previous
  /// observation is kept with its old stamp, so it goes stale. Returns the newest observation.
  const SpotObservation& process(const drivers::RgbdFrame& frame);

  /// The newest observation as seen at `now`: "no spot" (kStale) once older than max_age.
  SpotObservation latest(Timestamp now) const;

  /// Candidates of the last processed frame (best first) that are not on a steady light,
  /// for logging and benchmarks.
  const std::vector<SpotCandidate>& candidates() const { return candidates_; }
  void setCameraPose(const Eigen::Isometry3d& X_BaseCamera) { X_BaseCamera_ = X_BaseCamera; }
  void reset();

 private:
  /// The other part of a split beam stands higher than the track's (see above).
  bool rivalIsHigher(const drivers::RgbdFrame& frame, const SpotCandidate& spot,
                     const SpotCandidate& rival) const;
  /// Another part of a split beam inside the track's gate: the most confident candidate of
  /// this frame 8..gate_radius_px from `spot` that a candidate of the frame before lay within
  /// 4 px of, or null.
  const SpotCandidate* splitPartInGate(const SpotCandidate& spot) const;
  /// Follows the reported track's record: where it started, whether it is the user's.
  void recordTrack(const SpotCandidate& spot, Timestamp stamp, bool took_rival);

  std::unique_ptr<SpotDetector> detector_;
  Eigen::Isometry3d X_BaseCamera_;
  SpotPipelineParams params_;
  SteadyLightFilter steady_;
  TemporalGate gate_;
  SpotSmoother smoother_;
  std::vector<SpotCandidate> candidates_;
  SpotObservation latest_;
  bool any_frame_ = false;
  double surface_depth_m_ = 0.0;  ///< depth of the spot's surface in the last placed frame
  Eigen::Vector2d surface_pixel_{0.0, 0.0};  ///< the spot's pixel in that frame
  std::uint64_t surface_track_ = 0;          ///< the gate's track in that frame
  int surface_change_run_ = 0;               ///< frames in a row whose depth left that surface
  std::uint32_t retractions_ = 0;            ///< SpotObservation::retractions
  std::uint64_t retracted_track_ = 0;        ///< the gate's track last retracted
  // What is known of the gate's track, for retractions (recordTrack).
  std::uint64_t record_track_ = 0;            ///< the track recorded
  Eigen::Vector2d record_origin_{0.0, 0.0};  ///< where it was first reported [px]
  bool record_users_ = false;                 ///< it is the user's: never retracted
  std::optional<Eigen::Vector2d> users_pixel_;  ///< where a user's track was last reported
  Timestamp users_stamp_{0};                    ///< and when
  std::vector<Eigen::Vector2d> previous_pixels_;  ///< the last frame's candidates
  std::optional<Eigen::Vector2d> reported_pixel_;  ///< the spot the gate reported in that frame
  bool split_ = false;  ///< that frame showed two parts of a split beam in the track's gate
};

}  // namespace laserbt::perception
