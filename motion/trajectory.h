#pragma once
// A timed joint trajectory along a piecewise-linear joint path: on each segment the joints move
// together with a trapezoidal (or triangular) speed profile within every joint's velocity and
// acceleration limits, stopping at each waypoint. The motion therefore never leaves the path
// that was collision-checked. Time is seconds since the trajectory's start; the caller (the
// daemon) maps it to its Clock.

#include <vector>

#include "motion/robot_model.h"

namespace laserbt::motion {

/// State of the arm at one instant of a trajectory.
struct TrajectorySample {
  double time = 0.0;                               ///< [s] since the start
  JointVector position = JointVector::Zero();      ///< [rad]
  JointVector velocity = JointVector::Zero();      ///< [rad/s]
  JointVector acceleration = JointVector::Zero();  ///< [rad/s^2]
};

class Trajectory {
 public:
  /// An empty trajectory (duration 0, samples are all zero).
  Trajectory() = default;

  /// Times `waypoints` within `max_velocity` [rad/s] and `max_acceleration` [rad/s^2] (both
  /// per joint, > 0). Consecutive duplicates are dropped. Throws std::invalid_argument for an
  /// empty path or a non-positive limit.
  static Trajectory fromPath(const std::vector<JointVector>& waypoints,
                             const JointVector& max_velocity, const JointVector& max_acceleration);

  double duration() const { return duration_; }  ///< [s]
  bool empty() const { return waypoints_.empty(); }
  const std::vector<JointVector>& waypoints() const { return waypoints_; }

  /// The state at `time` [s], clamped to [0, duration()].
  TrajectorySample sample(double time) const;

  /// The same motion up to `time` [s], then a stop along the path at the largest deceleration
  /// the limits allow, so the arm stays on the checked path. The stop always fits before the
  /// current segment's end. Returns a copy of this trajectory when already at rest at `time`.
  Trajectory stoppedAt(double time) const;

 private:
  /// One phase of constant path acceleration on one segment: s(t) = s0 + v0 t + a t^2 / 2, with
  /// s the fraction of the segment travelled [0..1].
  struct Phase {
    double t0 = 0.0, duration = 0.0;
    double s0 = 0.0, v0 = 0.0, a = 0.0;  ///< [1], [1/s], [1/s^2]
    int segment = 0;
  };
  std::vector<JointVector> waypoints_;
  std::vector<double> segment_deceleration_;  ///< largest path deceleration per segment [1/s^2]
  std::vector<Phase> phases_;
  double duration_ = 0.0;
};

}  // namespace laserbt::motion
