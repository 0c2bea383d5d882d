#pragma once
// Chooses one spot among a frame's candidates using the recent track, and rejects single-frame
// flickers.
//
// The rule (documented in perception/DETECTOR.md, "Temporal gating"):
//  1. Candidates below min_confidence are ignored.
//  2. While a track is alive, the most confident candidate within gate_radius_px of the track's
//     last pixel continues it, even when a stronger candidate lies elsewhere.
//  3. A candidate that does not continue the track starts (or continues) a tentative track.
//     It is reported only once it was seen in confirm_frames consecutive frames, each within
//     gate_radius_px of the previous one. A confirmed tentative track replaces the old track
//     once the old one has gone takeover_missed_frames frames in a row without a consistent
//     candidate (at once when there is no track). One frame in which the detector misses the
//     spot therefore no longer hands the track to a steady LED beside it, which restarted
//     the dwell; the cost is one more frame before a jump elsewhere is followed.
//  4. A track that gets no consistent candidate survives max_missed_frames frames (reporting
//     no spot during them); after that it is dropped and any new spot must be confirmed again.
//  5. A frame in which the track is continued while a confirmed newcomer is in view as well
//     (rule 3's tentative track, seen in confirm_frames consecutive frames outside the track's
//     gate) shows two spots at once: rivalled() says so, and rival() is the newcomer. That is
//     what a beam split by an object's outline looks like (part on the object, part on the
//     surface behind it). The gate cannot tell which part is meant; the spot pipeline can,
//     from depth, and hands the track over with takeRival() (spot_pipeline.h). Parts closer
//     than the gate radius both lie in the track's gate; the pipeline tells those apart itself
//     and puts the track on the part it follows with moveTrack().
// So one bright flicker (an LED blink, a glint) is never reported, and the spot keeps being
// followed when a distractor appears next to it.

#include <Eigen/Core>

#include <cstdint>
#include <optional>
#include <vector>

#include "perception/spot_detector.h"

namespace laserbt::perception {

struct TemporalGateParams {
  double min_confidence = 0.55;  ///< the reference gates detections below 0.55, 0..1
  double gate_radius_px = 40.0;  ///< largest frame-to-frame move of one track [px]
  int confirm_frames = 2;        ///< consecutive frames before a new track is reported
  int max_missed_frames = 3;     ///< frames a track survives without a consistent candidate
  /// Frames in a row the track must have missed before a confirmed newcomer replaces it,
  /// 1..max_missed_frames + 1 (1: the first missed frame, as before).
  int takeover_missed_frames = 2;
};

class TemporalGate {
 public:
  /// Throws std::invalid_argument for confirm_frames < 1, max_missed_frames < 0,
  /// takeover_missed_frames outside 1..max_missed_frames + 1 or a non-positive gate radius.
  explicit TemporalGate(const TemporalGateParams& params = {});

  /// Feeds the candidates of one new frame (best first, as detectors return them).
  /// Returns the reported spot, or nothing.
  std::optional<SpotCandidate> update(const std::vector<SpotCandidate>& candidates);

  void reset();
  bool tracking() const { return track_.has_value(); }
  /// The last update continued the confirmed track while a confirmed newcomer was also in
  /// view, farther than gate_radius_px from it (rule 5): two spots at once.
  bool rivalled() const { return rivalled_; }
  /// The newcomer of a rivalled frame, nothing otherwise.
  std::optional<SpotCandidate> rival() const {
    return rivalled_ ? std::optional<SpotCandidate>(tentative_->last) : std::nullopt;
  }
  /// In a rivalled frame, makes the newcomer the track (a new trackId) and the old track the
  /// newcomer, so the frame stays rivalled; returns the new track's candidate. Nothing, and no
  /// change, in a frame that is not rivalled.
  std::optional<SpotCandidate> takeRival();
  /// After an update that continued the track, puts the track on `candidate` instead: the
  /// same track (same trackId), corrected to the other part of a split beam that lies inside
  /// its gate (spot_pipeline.h). Nothing happens without a track.
  void moveTrack(const SpotCandidate& candidate) {
    if (track_) track_->last = candidate;
  }
  /// The confirmed track's number (1, 2, ... in the order tracks were confirmed; a takeover is a
  /// new track), or 0 without one. Kept through the track's tolerated dropouts.
  std::uint64_t trackId() const { return track_ ? track_->id : 0; }
  /// Where the confirmed track was last seen (its last consistent candidate), or nothing.
  std::optional<Eigen::Vector2d> trackPixel() const {
    return track_ ? std::optional<Eigen::Vector2d>(track_->last.pixel) : std::nullopt;
  }

 private:
  struct Track {
    SpotCandidate last;
    int hits = 0;
    int missed = 0;
    std::uint64_t id = 0;
  };
  const SpotCandidate* nearest(const std::vector<SpotCandidate>& candidates,
                               const Eigen::Vector2d& pixel, const SpotCandidate* exclude) const;

  TemporalGateParams params_;
  std::optional<Track> track_;      // confirmed track
  std::optional<Track> tentative_;  // new track waiting for confirmation
  std::uint64_t tracks_confirmed_ = 0;
  bool rivalled_ = false;
};

}  // namespace laserbt::perception
