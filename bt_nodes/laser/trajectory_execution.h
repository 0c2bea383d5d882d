#pragma once
// Runs a planned motion::Trajectory on an arm driver, and stops it on the planned path.
//
// The planner's trajectory is sampled into timed waypoints (position and velocity) and sent as
// one drivers::JointTrajectory. stop() does not just brake each joint: it sends the rest of the
// motion as the trajectory's own path-preserving stop (motion::Trajectory::stoppedAt), so the
// arm stays on the path that was checked for collisions while it decelerates within its limits.

#include <optional>

#include "core/clock.h"
#include "drivers/arm.h"
#include "motion/trajectory.h"

namespace laserbt::laser {

struct TrajectoryExecutionParams {
  Duration sample_period = std::chrono::milliseconds(10);  ///< waypoint spacing [ns], > 0
};

class TrajectoryExecution {
 public:
  /// `arm` and `clock` must outlive this object. Throws std::invalid_argument when the arm
  /// does not have motion::kArmDof joints or the sample period is not positive.
  TrajectoryExecution(drivers::Arm& arm, const Clock& clock, TrajectoryExecutionParams params = {});

  /// Sends the trajectory, starting now. What the driver answered; on anything but kAccepted
  /// nothing moves and nothing is running.
  drivers::CommandStatus start(const motion::Trajectory& trajectory);
  /// Decelerates along the path from wherever the motion is now. Falls back to the driver's own
  /// stop() when the path-preserving stop is refused. Harmless when nothing runs.
  void stop();
  /// True while a trajectory started here has not reached its end (or its stop's end).
  bool running() const;
  /// Seconds since start(), on the clock; 0 when nothing was started.
  double elapsed() const;

 private:
  drivers::JointTrajectory sampled(const motion::Trajectory& t, Timestamp start, double from) const;

  drivers::Arm& arm_;
  const Clock& clock_;
  TrajectoryExecutionParams params_;
  std::optional<motion::Trajectory> active_;
  Timestamp started_{0};
};

}  // namespace laserbt::laser
