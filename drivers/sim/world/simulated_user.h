#pragma once
// A simulated person pointing a head-worn laser: the head turns toward scripted targets with
// a minimum-jerk profile and trembles a little.
//
// Gaze: the laser leaves the head position `head` [m, base_link] along the direction with
// azimuth `yaw` (about base z, 0 = +x) and elevation `pitch` (up from the horizontal) [rad].
// A turn from gaze g0 to g1 takes T = clamp(min_turn + turn_per_rad * angle, min_turn,
// max_turn) seconds, angle being the great-circle angle between the two directions, and
// follows g(t) = g0 + (g1 - g0) * s(t / T), s(x) = 10x^3 - 15x^4 + 6x^5 (minimum jerk).
// Tremor: on each of yaw and pitch, the sum of three sinusoids of seeded random phase with
// amplitudes 0.5, 0.3 and 0.2 * tremor_amplitude, in the 0.3-1 Hz (postural sway), 1-3 Hz and
// 6-10 Hz (physiological tremor) bands, so |tremor| <= tremor_amplitude per axis. It is a
// function of time only: the same seed gives the same tremor at any step size.

#include <Eigen/Geometry>

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "core/clock.h"

namespace laserbt::drivers::sim::world {

/// Where the user looks.
struct UserTarget {
  enum class Kind {
    kPoint,     ///< a point [m, base_link]
    kButton,    ///< the centre of a keyboard button, by name
    kLookAway,  ///< up into the air (no surface: no spot)
    kOffTable,  ///< down beside the table, onto the floor (no spot)
  };
  Kind kind = Kind::kPoint;
  Eigen::Vector3d point{0.45, 0.0, 0.0};
  std::string button;

  static UserTarget toward(const Eigen::Vector3d& point_base);
  static UserTarget onButton(const std::string& name);
  static UserTarget lookAway();
  static UserTarget offTable();
};

/// One step of a script: start turning to `target` at time `at`.
struct UserScriptStep {
  Timestamp at{0};  ///< on the world's clock
  UserTarget target;
};

/// Parameters of SimulatedUser. Defaults: the reference seat, turns of 0.35..2.5 s, 3 mrad tremor.
struct UserParams {
  Eigen::Vector3d head{1.05, 0.0, 0.45};  ///< laser origin [m, base_link]
  double min_turn_s = 0.35;               ///< shortest turn [s], > 0
  double turn_s_per_rad = 1.5;            ///< extra turn time per radian of gaze change [s/rad]
  double max_turn_s = 2.5;                ///< longest turn [s]
  double tremor_amplitude = 0.003;        ///< bound of the tremor per axis [rad], >= 0
  /// "Look away": this elevation above the horizontal, facing -x [rad].
  double look_away_pitch = 0.5;
  /// "Off the table": the floor point looked at [m, base_link] (beside the table).
  Eigen::Vector3d off_table_point{1.2, -0.6, -0.75};
};

class SimulatedUser {
 public:
  /// `buttons`: keyboard button centres by name [m, base_link]; `initial_target`: where the
  /// gaze starts (at rest). Throws std::invalid_argument on bad parameters (value in message).
  SimulatedUser(const UserParams& params, std::map<std::string, Eigen::Vector3d> buttons,
                const Eigen::Vector3d& initial_target, std::uint64_t seed);

  /// Starts a turn from the current gaze (where the head is at `now`) to `target`. Throws
  /// std::invalid_argument for an unknown button (the message names it) or a target at the head.
  void turnTo(const UserTarget& target, Timestamp now);
  /// Replaces the script; steps are started by step() when their time comes (sorted by time).
  /// Throws std::invalid_argument naming an unknown button (checked here, not mid-run).
  void setScript(std::vector<UserScriptStep> script);
  /// Starts the script steps due at `now`.
  void step(Timestamp now);

  const Eigen::Vector3d& head() const { return p_.head; }
  /// Gaze at `t` without tremor: (yaw, pitch) [rad].
  Eigen::Vector2d gaze(Timestamp t) const;
  /// Tremor at `t`: (yaw, pitch) offsets [rad].
  Eigen::Vector2d tremor(Timestamp t) const;
  /// Unit laser direction at `t` [base_link], tremor included.
  Eigen::Vector3d laserDirection(Timestamp t) const;
  /// Whether a turn is in progress at `t`, and when the current one ends.
  bool turning(Timestamp t) const { return t < turn_end_; }
  Timestamp turnEnd() const { return turn_end_; }
  /// Duration of a turn over `angle` [rad].
  Duration turnDuration(double angle) const;
  /// (yaw, pitch) of the direction from the head toward `point` [m, base_link].
  Eigen::Vector2d gazeToward(const Eigen::Vector3d& point) const;

 private:
  UserParams p_;
  std::map<std::string, Eigen::Vector3d> buttons_;
  Eigen::Vector2d from_{0, 0}, to_{0, 0};
  Timestamp turn_start_{0}, turn_end_{0};
  std::vector<UserScriptStep> script_;
  std::size_t next_step_ = 0;
  double phase_[2][3] = {};
  double freq_[2][3] = {};
};

}  // namespace laserbt::drivers::sim::world
