#pragma once
// Decides when the spot has rested: within a radius of its running centre for a dwell time,
// tolerating short dropouts.
//
// Rule: the dwell starts at the first present observation. Each present observation within
// radius_m of the mean of the dwell's points so far joins the dwell. One farther away starts
// an excursion: the excursion's points (each within radius_m of the excursion's own mean, or
// the excursion starts again at the new point) are kept apart, and while it lasts the dwell
// cannot become stable. When the spot comes back within max_dropout_s of its last point in
// the dwell, the excursion is forgotten (a glint or an LED reported for a frame or two, a
// twitch); when it lasts longer, the dwell restarts as the excursion, from its first point and
// time, so moving to a new target costs no time. Observations that are not present are
// tolerated for up to max_dropout_s in a row; a longer dropout ends the dwell. The dwell is
// stable once a point of it has been seen dwell_time_s or more after its start and the spot
// is not on an excursion: a dropout bridges a gap inside the dwell, never its end. (Until
// 24 Dec 2026 the dwell clock ran on through a tolerated dropout and could complete in one:
// with 0.5 s of tolerance a 1 s dwell of a light seen for half a second, then gone, was
// stable.) Once stable, it stays so through a tolerated dropout. The dwell point
// is the mean of the dwell's points. A dwell that an excursion replaced is remembered: while
// the spot keeps going back there (a beam at an object's edge that slips whole to the table
// behind and back), the new dwell needs dwell_time_s since the last return too, so neither
// place completes until the spot has settled on one. An observation whose retraction count
// (SpotObservation::retractions) differs from the one before ends the dwell first: the spot it
// held turned out to be a steady light.
// (Until 14 Dec 2026 any point outside the radius restarted the dwell at once; on the dwell
// clips of perception/DETECTOR.md one frame's switch to a steady LED beside the spot restarted
// 3 s dwells that were otherwise complete.)

#include <Eigen/Core>

#include <cstdint>
#include <optional>
#include <string>

#include "core/clock.h"
#include "perception/spot_observation.h"

namespace laserbt::perception {

struct DwellParams {
  double radius_m = 0.04;      ///< paper: 0.04 m [m]
  double dwell_time_s = 3.0;   ///< paper: 3 s for the environment, 1 s for buttons [s]
  /// Longest tolerated run of missing observations [s]. 0.5 s since 24 Dec 2026 (0.3 s
  /// before): more selections on the dwell clips, and retractions keep a steady light from
  /// bridging its stints into a dwell (perception/DETECTOR.md, "The dwell's dropout tolerance").
  double max_dropout_s = 0.5;
};

struct DwellState {
  bool dwelling = false;                 ///< a dwell is under way
  bool stable = false;  ///< a point of the dwell was seen dwell_time_s after its start
  Eigen::Vector3d point{0.0, 0.0, 0.0};  ///< mean of the dwell's points, base_link [m]
  double held_s = 0.0;                   ///< time since the dwell started [s]
  /// Time from the start to the dwell's last point seen, over dwell_time_s, clamped to 0..1:
  /// it stands still during a dropout.
  double progress = 0.0;
};

class DwellTracker {
 public:
  /// Throws std::invalid_argument for a non-positive radius or dwell time, or a negative
  /// dropout tolerance.
  explicit DwellTracker(const DwellParams& params = {});

  /// Feeds the observation current at `now` (pass it through freshObservation first), also
  /// when it has no spot: its retraction count matters whatever its status. Returns the state
  /// after it. Calls with a time earlier than the previous one are treated as `now` equal to
  /// the previous time.
  const DwellState& update(const SpotObservation& obs, Timestamp now);
  const DwellState& state() const { return state_; }
  void reset();

 private:
  void forgetExcursion();

  DwellParams params_;
  DwellState state_;
  Eigen::Vector3d sum_{0.0, 0.0, 0.0};
  long count_ = 0;
  Timestamp start_{0};
  Timestamp last_seen_{0};  ///< last present observation in the dwell
  Timestamp last_now_{0};
  // The excursion under way (points outside the dwell's radius), when excursion_count_ > 0.
  Eigen::Vector3d excursion_sum_{0.0, 0.0, 0.0};
  long excursion_count_ = 0;
  Timestamp excursion_start_{0};
  std::uint32_t retractions_ = 0;  ///< the count of the last observation fed
  std::optional<Eigen::Vector3d> previous_point_;  ///< the dwell that an excursion replaced
  std::optional<Timestamp> back_at_previous_;       ///< when the spot last went back there
};

/// The same rule for discrete targets (keyboard buttons): stable once the same key has been
/// reported again dwell_time_s or more after it was first, tolerating gaps of up to
/// max_dropout_s without a key (or with another key: a brief excursion over a neighbour does not
/// restart the dwell on the original key), but never completing in one.
struct KeyDwellParams {
  double dwell_time_s = 1.0;   ///< paper: 1 s for buttons [s]
  double max_dropout_s = 0.5;  ///< [s]
};

class KeyDwellTracker {
 public:
  /// Throws std::invalid_argument for a non-positive dwell time or negative dropout.
  explicit KeyDwellTracker(const KeyDwellParams& params = {});
  /// `key`: the key the spot is on at `now`, or nothing. Returns the key once stable.
  std::optional<std::string> update(const std::optional<std::string>& key, Timestamp now);
  const std::string& currentKey() const { return key_; }  ///< empty when no dwell
  double progress() const { return progress_; }           ///< 0..1, up to the last sighting
  void reset();

 private:
  KeyDwellParams params_;
  std::string key_;
  Timestamp start_{0};
  Timestamp last_seen_{0};
  double progress_ = 0.0;
};

}  // namespace laserbt::perception
