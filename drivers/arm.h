#pragma once
// The arm interface: joint-space commands in, joint state out. Joint order, names and limits
// come from info(); every vector below is in that order. Positions are [rad] for revolute and
// [m] for prismatic joints, velocities [rad/s or m/s], accelerations [rad/s^2 or m/s^2].

#include <chrono>
#include <string>
#include <vector>

#include "core/clock.h"
#include "drivers/device_status.h"
#include "drivers/types.h"

namespace laserbt::drivers {

/// Joint names and limits. Constant for the lifetime of the arm.
struct ArmInfo {
  std::string name;                      ///< driver-chosen, for logs
  std::vector<std::string> joint_names;  ///< model joint order
  std::vector<double> min_position;      ///< lower position limit per joint [rad or m]
  std::vector<double> max_position;      ///< upper position limit per joint [rad or m]
  std::vector<double> max_velocity;      ///< per joint, > 0 [rad/s or m/s]
  std::vector<double> max_acceleration;  ///< per joint, > 0, used to decelerate [rad/s^2]
  /// Longest validity of a velocity command (the watchdog). The paper's Cartesian layer uses
  /// 0.1 s; drivers take it from their parameters.
  Duration velocity_command_timeout = std::chrono::milliseconds(100);
};

/// Move to `position`, arriving `move_time` after the command is accepted.
struct JointPositionCommand {
  std::vector<double> position;  ///< target per joint [rad or m]
  Duration move_time{0};         ///< > 0 [ns]
};

/// Move at `velocity` until the command expires.
///
/// The command is valid from its arrival until min(stamp + valid_for, arrival +
/// ArmInfo::velocity_command_timeout); valid_for = 0 means "the full timeout". Once it
/// expires the arm decelerates to rest within max_acceleration BY ITSELF.
struct JointVelocityCommand {
  std::vector<double> velocity;  ///< per joint [rad/s or m/s], |v| <= max_velocity
  Timestamp stamp{0};            ///< when the sender issued it, on the arm's Clock
  Duration valid_for{0};         ///< requested validity [ns], >= 0; 0 = the driver's timeout
};

/// One timed point of a trajectory.
struct JointWaypoint {
  Duration time_from_start{0};   ///< [ns] after JointTrajectory::start, strictly increasing
  std::vector<double> position;  ///< per joint [rad or m]
  std::vector<double> velocity;  ///< per joint [rad/s or m/s], or empty (driver interpolates)
};

/// A sequence of timed waypoints. The motion starts from the arm's current position at
/// `start`; a start in the past (or 0) means "now", shifting the whole trajectory. A first
/// waypoint at time 0 must be the current position (within the driver's tolerance), otherwise
/// the trajectory is rejected with kRejectedLimits (it would need an infinite speed). At the
/// last waypoint the arm comes to rest and becomes kIdle.
struct JointTrajectory {
  Timestamp start{0};  ///< on the arm's Clock
  std::vector<JointWaypoint> points;
};

/// What the arm is doing.
enum class ArmActivity {
  kIdle,        ///< at rest, holding position
  kTrajectory,  ///< following a trajectory or position command
  kVelocity,    ///< following a velocity command
  kStopping,    ///< decelerating after stop() or after a velocity command expired
  kFaulted,     ///< stopped because of a fault; see fault()
};

/// A robot arm.
///
/// Contract every implementation honours:
/// - A velocity command expires (see JointVelocityCommand); when no new command arrives in
///   time the driver decelerates to rest on its own, without any call from the caller. A
///   crashed or stalled caller therefore never leaves the arm moving.
/// - A new command replaces the current one (no queueing). stop() decelerates to rest
///   within max_acceleration and is always accepted, faulted or not.
/// - A command that cannot be executed is rejected with a CommandStatus and changes nothing.
///   While faulted, every motion command returns kRejectedFault until clearFault() succeeds.
/// - No method throws; all methods may be called from any thread.
class Arm {
 public:
  virtual ~Arm() = default;
  virtual ArmInfo info() const = 0;
  /// Fills `out` with the state now (stamp on the arm's Clock). Reuses `out`'s storage.
  virtual void readState(JointState& out) = 0;
  virtual CommandStatus commandPositions(const JointPositionCommand& command) = 0;
  virtual CommandStatus commandVelocities(const JointVelocityCommand& command) = 0;
  virtual CommandStatus commandTrajectory(const JointTrajectory& trajectory) = 0;
  virtual void stop() = 0;
  virtual ArmActivity activity() = 0;
  /// The current fault (code kNone when healthy).
  virtual Fault fault() = 0;
  /// Returns kAccepted when the arm is healthy afterwards (also when there was no fault),
  /// kRejectedFault when the cause persists (e-stop still engaged).
  virtual CommandStatus clearFault() = 0;

  /// Convenience for code off the control loop (allocates).
  JointState state() {
    JointState s;
    readState(s);
    return s;
  }
};

constexpr std::string_view toString(ArmActivity a) {
  switch (a) {
    case ArmActivity::kIdle:
      return "idle";
    case ArmActivity::kTrajectory:
      return "trajectory";
    case ArmActivity::kVelocity:
      return "velocity";
    case ArmActivity::kStopping:
      return "stopping";
    case ArmActivity::kFaulted:
      return "faulted";
  }
  return "unknown";
}

}  // namespace laserbt::drivers
