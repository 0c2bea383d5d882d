#pragma once
// What the laser-interface nodes may use of the process that runs them (the daemon, the
// simulation harness, or a test's fake). Interfaces only: no concrete driver, no simulator.
//
// Threads: every member may be called from the tree thread while the camera and control
// threads run; implementations make that safe. Observations and commands are stamped on
// clock(), the clock the camera stamps its frames with.

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/clock.h"
#include "drivers/arm.h"
#include "drivers/feedback.h"
#include "drivers/gripper.h"
#include "motion/collision_world.h"
#include "motion/motion_config.h"
#include "motion/robot_model.h"
#include "motion/twist_controller.h"
#include "perception/keyboard_layout.h"
#include "perception/spot_observation.h"

namespace laserbt::laser {

class RobotContext {
 public:
  virtual ~RobotContext() = default;

  // ---- perception ----
  /// The newest observation from the camera thread (status kNoSpot, stamp 0 before any frame).
  /// It is not aged here: a node compares `stamp` with clock().now().
  virtual perception::SpotObservation latestObservation() const = 0;
  /// The configured keyboard layout (replaced on hot reload); null when none is configured.
  virtual std::shared_ptr<const perception::KeyboardLayout> keyboardLayout() const = 0;

  // ---- motion ----
  virtual const motion::RobotModel& robotModel() const = 0;
  /// Planner, collision and twist parameters (the motion config file's, or defaults).
  virtual const motion::MotionConfig& motionConfig() const = 0;
  /// A new collision world holding the current static obstacles (and occupancy, when mapped),
  /// owned by the caller: planners on the tree thread never share one with the control loop.
  virtual std::unique_ptr<motion::CollisionWorld> makeCollisionWorld() const = 0;
  /// A named joint configuration ("home", ...) [rad], or nullopt when unknown.
  virtual std::optional<motion::JointVector> namedPose(const std::string& name) const = 0;
  /// Names namedPose() knows, for error messages.
  virtual std::vector<std::string> namedPoseNames() const = 0;
  /// Fraction of the nominal speeds used by motions and jogs, (0, 1]; 1 at start.
  virtual double speedScale() const = 0;
  virtual void setSpeedScale(double scale) = 0;

  // ---- commands (forwarded by the control loop while fresh) ----
  /// Joint velocity [rad/s, arm joint order], stamped now; must be refreshed within the
  /// command timeout or the control loop stops the arm.
  virtual void commandJointVelocity(const std::vector<double>& velocity) = 0;
  /// Cartesian jog, stamped now: the control loop runs the twist controller on it at its own
  /// rate on the measured joints (limits, singularity and collision slow-down included). Same
  /// freshness rule as commandJointVelocity. Speeds are scaled by speedScale() there.
  virtual void commandTwist(const motion::TwistCommand& twist) = 0;
  /// Drops any velocity or twist command; the control loop stops the arm at its next step.
  virtual void clearCommand() = 0;

  // ---- devices ----
  virtual drivers::Arm& arm() = 0;
  virtual drivers::Gripper* gripper() = 0;    ///< null when none is configured
  virtual drivers::Feedback* feedback() = 0;  ///< null when none is configured
  virtual const Clock& clock() const = 0;

  // ---- reporting ----
  /// The point [m, base_link] the arm is now moving to (PlanAndGo), for the run log and plots;
  /// nullopt when the motion ended or was halted.
  virtual void announceTarget(const std::optional<Eigen::Vector3d>& p_BaseTarget) = 0;
  /// A failure in normal operation the person running the system must hear about (no plan to
  /// the pointed target, the gripper faulted): `kind` "planning", "gripper", "arm", ...;
  /// `node_path` the reporting node's path. The daemon records it (API, log) and stops the arm.
  /// The node still returns FAILURE itself.
  virtual void reportFailure(const std::string& kind, const std::string& node_path,
                             const std::string& message) = 0;
};

}  // namespace laserbt::laser
