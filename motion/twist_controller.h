#pragma once
// Keyboard jog: a commanded tool twist becomes joint velocities, one step at a time, with the
// safety behaviour of moveit_servo in plain C++ (no middleware, no clock of its own, no
// allocation in step()). The caller runs it at a fixed rate (>= 250 Hz) and hands it the time:
//
//   controller.setCommand(cmd);                           // whenever a command arrives
//   JointVector qd = controller.step(clock.now(), q).velocity;  // every period, to the driver
//
// Per step: damped least-squares differential IK; singularity slow-down between two
// condition-number thresholds and a halt beyond the upper one (only when moving towards the
// singularity); slow-down and stop near joint limits; slow-down near obstacles reaching zero at
// contact (only when approaching); joint velocity and acceleration limits; and a watchdog that
// brings the arm to rest when no fresh command arrived for watchdog_timeout. All scalings scale
// the whole joint velocity vector, so the tool keeps its direction while slowing down.

#include <Eigen/Core>

#include <cstdint>

#include "core/clock.h"
#include "motion/collision_world.h"
#include "motion/robot_model.h"

namespace laserbt::motion {

enum class TwistFrame {
  kBase,  ///< base_link axes
  kTool,  ///< the tool frame's axes (e.g. yaw about the gripper's pointing axis = angular z)
};

/// A velocity command for the tool origin. The rotation is about the tool origin.
struct TwistCommand {
  Eigen::Vector3d linear = Eigen::Vector3d::Zero();   ///< [m/s]
  Eigen::Vector3d angular = Eigen::Vector3d::Zero();  ///< [rad/s]
  TwistFrame linear_frame = TwistFrame::kBase;
  TwistFrame angular_frame = TwistFrame::kTool;
  Timestamp stamp{0};  ///< when the command was issued, on the controller's caller's clock
};

struct TwistControllerParams {
  double watchdog_timeout = 0.1;   ///< [s] a command older than this counts as "stop"
  double nominal_period = 0.002;   ///< [s] used for the first step; dt is clamped to 2x this
  double max_linear_speed = 0.1;   ///< [m/s] commands are clamped to this
  double max_angular_speed = 0.5;  ///< [rad/s] commands are clamped to this
  /// Condition number of the Jacobian (mixed units, as moveit_servo) where slowing down
  /// starts and where the arm halts. The reference arm stays below ~45 over the workspace.
  double singularity_slowdown_threshold = 50.0;
  double singularity_halt_threshold = 100.0;
  double damping = 0.05;             ///< largest DLS damping, reached at the halt threshold [1]
  double joint_limit_margin = 0.15;  ///< [rad] slow down inside this distance to a limit
  double joint_limit_stop = 0.002;   ///< [rad] stop moving towards a limit inside this distance
  /// Obstacle distance [m] (padded surfaces) where slowing starts and where speed reaches 0.
  double collision_slowdown_distance = 0.05;
  double collision_stop_distance = 0.0;
  double velocity_scale = 1.0;      ///< fraction of the URDF velocity limits, (0, 1]
  double acceleration_scale = 1.0;  ///< fraction of the URDF acceleration limits, (0, 1]
};

/// Why a step is slower than commanded (bit flags).
enum TwistLimit : std::uint32_t {
  kTwistNone = 0,
  kTwistWatchdog = 1u << 0,           ///< no fresh command: decelerating to rest
  kTwistSingularity = 1u << 1,        ///< slowed near a singularity
  kTwistSingularityHalt = 1u << 2,    ///< halted beyond the upper threshold
  kTwistJointLimit = 1u << 3,         ///< slowed or stopped near a joint limit
  kTwistCollision = 1u << 4,          ///< slowed or stopped near an obstacle
  kTwistVelocityLimit = 1u << 5,      ///< a joint velocity limit scaled the motion
  kTwistAccelerationLimit = 1u << 6,  ///< the acceleration limit shaped this step
};

struct TwistStepResult {
  JointVector velocity = JointVector::Zero();  ///< joint velocity command [rad/s]
  double scale = 0.0;                          ///< product of the safety scalings applied, 0..1
  double condition_number = 0.0;               ///< of the Jacobian at q
  double obstacle_distance = 0.0;     ///< [m] nearest obstacle (capped at the slowdown distance)
  std::uint32_t limits = kTwistNone;  ///< TwistLimit flags
};

class TwistController {
 public:
  /// `world` may be null (no collision scaling). Throws std::invalid_argument on bad params.
  TwistController(const RobotModel& model, const CollisionWorld* world,
                  TwistControllerParams params = {});

  /// Replaces the command; it stays in force until watchdog_timeout after its stamp.
  void setCommand(const TwistCommand& command);
  /// Drops the command: the next steps decelerate to rest.
  void clearCommand();
  /// Forgets the last output (e.g. after the arm was moved by a trajectory); `velocity` is the
  /// arm's current joint velocity [rad/s].
  void reset(const JointVector& velocity = JointVector::Zero());

  /// One control step at time `now` for the measured joint positions q [rad].
  TwistStepResult step(Timestamp now, const JointVector& q);

  const TwistControllerParams& params() const { return params_; }

 private:
  double conditionNumber(const Jacobian& J) const;

  const RobotModel& model_;
  const CollisionWorld* world_;
  TwistControllerParams params_;
  TwistCommand command_;
  bool has_command_ = false;
  JointVector last_velocity_ = JointVector::Zero();
  Timestamp last_step_{0};
  bool stepped_ = false;
};

}  // namespace laserbt::motion
