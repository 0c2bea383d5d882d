#pragma once
// Clip evaluation for `laserbt eval-detector`: a folder with clips.csv (written by
// `laserbt render --set dwell_clips`, format in drivers/sim/world/dwell_clips.h) is also run
// clip by clip through the daemon's spot path -- the detector's candidates, the temporal gate,
// depth, base frame, smoothing, freshness -- into two dwell trackers, 3 s (the environment)
// and 1 s (buttons), radius 0.04 m as the paper. What a user meets: whether resting the spot
// selects the target, how long it takes, and whether anything is ever selected that the user
// did not point at.
//
// Per clip and tracker the first stable dwell decides (the daemon would act on it):
// - the user points at a target: "selected" when the dwell point lies within 0.04 m of the
//   target, "wrong place" when farther (the arm would go somewhere else), "missed" without one;
// - the laser is off: any stable dwell is a "false selection" (an LED or a glint held still).

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "apps/bench_stats.h"  // kCorrectPx
#include "drivers/types.h"
#include "perception/dwell_tracker.h"
#include "perception/spot_detector.h"
#include "perception/spot_pipeline.h"

namespace laserbt::apps {

/// One row of clips.csv.
struct ClipRow {
  int clip = 0;
  std::string first_image;
  int frames = 0;
  double fps = 30.0;
  bool spot = false;
  double arrive_s = 0.0;
  Eigen::Vector3d target{0.0, 0.0, 0.0};
  Eigen::Isometry3d X_BaseCamera = Eigen::Isometry3d::Identity();
  drivers::CameraIntrinsics intrinsics;
  /// Each frame's time [s] from the clip's first (clips cut from a recording, whose frames
  /// need not be evenly spaced); empty: frame i at i / fps.
  std::vector<double> stamps_s;
};

/// Reads clips.csv. On a malformed line returns false with "FILE:LINE: error: ..." in `error`.
bool readClips(const std::filesystem::path& path, std::vector<ClipRow>& clips, std::string& error);

/// The outcome of one dwell tracker over one clip.
struct DwellOutcome {
  enum class Kind { kNone, kSelected, kWrongPlace, kFalseSelection };
  Kind kind = Kind::kNone;
  double after_arrival_s = 0.0;  ///< stable time minus the clip's arrive_s
  double error_m = 0.0;          ///< dwell point to target (clips with a target)
};

/// How the judge's two dwell trackers (3 s and 1 s, radius 0.04 m) are set.
struct ClipDwellParams {
  double max_dropout_s = perception::DwellParams{}.max_dropout_s;  ///< >= 0 [s]
  /// The dwells start again on a retraction (perception::SpotObservation::retractions), as the
  /// tree's do; false measures them as they were before retractions (24 Dec 2026).
  bool retractions = true;
};

/// Feeds one clip's frames, in order, through the spot path and the dwell trackers.
class ClipJudge {
 public:
  /// `path`: the spot path's settings, the daemon's (gate, steady lights; camera pose and
  /// intrinsics come from the clip).
  explicit ClipJudge(const ClipRow& clip, const perception::SpotPipelineParams& path = {},
                     const ClipDwellParams& dwell = {});
  ~ClipJudge();
  ClipJudge(ClipJudge&&) noexcept;
  ClipJudge& operator=(ClipJudge&&) noexcept;

  /// Frame `index` (0-based in the clip) with the candidates the detector found in it.
  /// `frame` holds the colour and depth images as read; its stamp, sequence and intrinsics are
  /// set here from the clip (so one frame buffer serves every detector's judge unchanged).
  /// `label`: where the spot is in this frame (nothing: the camera does not record one), for
  /// the per-frame counts below; without it they stay 0.
  void frame(int index, const std::vector<perception::SpotCandidate>& candidates,
             drivers::RgbdFrame& frame, const std::optional<Eigen::Vector2d>* label = nullptr);
  /// Frames of the clip in which the pipeline reported a spot.
  int reportedFrames() const;
  /// Frames given with a label; those with a visible spot, and those of them in which the
  /// pipeline reported it within kCorrectPx.
  int labelledFrames() const;
  int spotFrames() const;
  int rightFrames() const;
  /// Labelled frames in which the pipeline reported a spot that is not there (no visible spot,
  /// or farther than kCorrectPx from it): what the dwell trackers are fed that is wrong.
  int wrongFrames() const;
  /// Those of them with no visible spot at all (the spot path's false positives).
  int falseFrames() const;
  /// Where the pipeline reported the spot in those frames [px], in frame order.
  const std::vector<Eigen::Vector2d>& falsePixels() const;
  /// Frames in which the gate passed a spot but depth could not place it (SpotStatus::kNoDepth).
  int noDepthFrames() const;
  /// Tracks the spot path retracted in the clip (perception::SpotObservation::retractions):
  /// followed as the spot until the steady-light filter knew them for lights.
  int retractions() const;
  DwellOutcome environment() const;  ///< the 3 s tracker
  DwellOutcome button() const;       ///< the 1 s tracker

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Header and one row of the per-clip file (`eval-detector --per-clip`): the clip's outcome
/// for one detector (selected, wrong_place, missed, false_selection, none), seconds after
/// arrival and metres from the target of each tracker's first stable dwell, then the labelled
/// spot frames, the frames reported right, wrong and false (ClipJudge::rightFrames, ...) and
/// the retractions.
extern const char* const kPerClipHeader;
std::string perClipRow(const std::string& dataset, const ClipRow& clip, const std::string& detector,
                       const ClipJudge& judge);

/// Counts of one detector over all clips.
class ClipTally {
 public:
  void add(const ClipRow& clip, const ClipJudge& judge);
  int clips() const { return clips_; }
  /// {"clips", "spot_clips", "laser_off_clips", "frames", "frames_reported",
  /// "unrecorded_spot_clips" (clips with a target whose spot no frame records), "spot_frames",
  /// "tracked_recall" (right / spot frames), "false_frames", "tracked_false_positive_rate" (false
  /// frames / labelled frames without a spot), "wrong_frames", "wrong_frame_rate" (wrong / labelled
  /// frames), "retractions" (in clips with a target), "laser_off_retractions", "dwell_3s":
  /// {...}, "dwell_1s": {...}}; each
  /// dwell object: selected, wrong_place, missed, selection_rate, false_selections,
  /// median_s_after_arrival, max_s_after_arrival.
  nlohmann::json json() const;

 private:
  struct PerTracker {
    int selected = 0, wrong_place = 0, missed = 0, false_selections = 0;
    std::vector<double> after_arrival_s;
    void add(const DwellOutcome& o);
    nlohmann::json json(int spot_clips) const;
  };
  int clips_ = 0, spot_clips_ = 0, reported_frames_ = 0, frames_ = 0;
  int labelled_frames_ = 0, spot_frames_ = 0, right_frames_ = 0, wrong_frames_ = 0;
  int false_frames_ = 0, unrecorded_spot_clips_ = 0;
  int retractions_ = 0, laser_off_retractions_ = 0;
  PerTracker environment_, button_;
};

}  // namespace laserbt::apps
