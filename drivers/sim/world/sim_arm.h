#pragma once
// A simulated arm that honours the drivers::Arm contract on simulated time.
//
// Model: each joint's velocity follows a desired velocity through a first-order lag (time
// constant `time_constant`), with |acceleration| <= max_acceleration and |velocity| <=
// max_velocity. The desired velocity is the command (velocity mode), zero (stopping,
// faulted), or the reference's velocity plus a position correction (trajectories and
// position commands: v_ref + time_constant * a_ref + (q_ref - q) / (4 * time_constant): the
// acceleration feed-forward cancels the lag, the correction is critically damped).
//
// Position commands follow a cubic from rest to rest over move_time; they are accepted when
// the average speed is within max_velocity (the cubic peaks at 1.5 times the average, and a
// clipped peak makes the arm arrive late). Trajectories are cubic Hermite splines through the
// waypoints (given velocities, or: zero at the ends, the mean of the neighbouring secants
// inside, zero where the motion reverses). Reaching a position limit while moving faults the
// arm with kJointLimit (the joint stops at the limit, the others decelerate).
//
// Stepping: the state advances from the time of the last update to clock.now() in fixed
// sub-steps of at most `max_substep` whenever step() or any public method is called, so
// commands take effect at the clock's time and expiry needs no call from the caller as long
// as someone (SimWorld::step) steps the arm. Thread-safe (one mutex).

#include <chrono>
#include <memory>
#include <mutex>
#include <vector>

#include "core/clock.h"
#include "drivers/arm.h"

namespace laserbt::drivers::sim::world {

/// Parameters of SimArm. Defaults: a 6-joint arm, +-2.9 rad, 1 rad/s, 4 rad/s^2, 50 ms lag.
struct SimArmParams {
  ArmInfo info = defaultInfo();
  std::vector<double> initial_position;  ///< [rad or m]; empty = all zeros (clamped to limits)
  Duration time_constant = std::chrono::milliseconds(50);  ///< first-order velocity lag, > 0
  double start_tolerance = 1e-3;   ///< max |q - first waypoint| at time 0 [rad or m]
  double arrive_tolerance = 1e-3;  ///< |q - goal| to count as arrived [rad or m]
  double rest_velocity = 1e-3;     ///< |v| below this counts as rest [rad/s or m/s]
  Duration max_substep = std::chrono::milliseconds(1);  ///< integration step, > 0

  /// "sim_arm", joints joint_1..joint_6, limits +-2.9 rad, 1 rad/s, 4 rad/s^2, 0.1 s timeout.
  static ArmInfo defaultInfo();
};

/// The simulated arm. All vectors are in ArmInfo::joint_names order.
class SimArm final : public Arm {
 public:
  /// Throws std::invalid_argument naming the offending value: empty or mismatched limit
  /// vectors, min >= max, non-positive velocity/acceleration/timeout/time constant/substep, an
  /// initial position of the wrong size or outside the limits.
  SimArm(const Clock& clock, SimArmParams params);
  ~SimArm() override;

  /// Advances the simulation to `now` (>= the last update; earlier times are ignored).
  void step(Timestamp now);
  /// Joint positions now, without the rest of the state [rad or m] (no allocation after the
  /// first call when `out` has the right size).
  void positions(std::vector<double>& out);

  /// Faults the arm as a real driver would (e.g. kCollision, kOverload); it decelerates to
  /// rest. kNone is ignored.
  void injectFault(FaultCode code, const std::string& message);
  /// Engages or releases the emergency stop: engaging faults with kEmergencyStop; while it is
  /// engaged clearFault() returns kRejectedFault.
  void setEmergencyStop(bool engaged);

  ArmInfo info() const override;
  void readState(JointState& out) override;
  CommandStatus commandPositions(const JointPositionCommand& command) override;
  CommandStatus commandVelocities(const JointVelocityCommand& command) override;
  CommandStatus commandTrajectory(const JointTrajectory& trajectory) override;
  void stop() override;
  ArmActivity activity() override;
  Fault fault() override;
  CommandStatus clearFault() override;

 private:
  struct State;
  const Clock& clock_;
  std::unique_ptr<State> s_;
  mutable std::mutex mutex_;
};

}  // namespace laserbt::drivers::sim::world
