#pragma once
// The example plugin's arm: a kinematic arm that integrates its commands exactly on the Clock it
// is given (no thread: the state is brought up to date lazily on every call, so a ManualClock
// makes it deterministic). It honours the velocity-command expiry of drivers/arm.h.

#include <chrono>
#include <mutex>
#include <vector>

#include "drivers/arm.h"
#include "drivers/plugin_params.h"

namespace laserbt::drivers::example {

/// Parameters (plugin keys in brackets). Limits are the same for every joint.
struct ExampleArmParams {
  int joints = 6;                                              ///< [joints] 1..32
  Duration velocity_timeout = std::chrono::milliseconds(100);  ///< [velocity_timeout_s] > 0
  double max_velocity = 1.0;                                   ///< [max_velocity] > 0 [rad/s]
  double max_acceleration = 4.0;                               ///< [max_acceleration] > 0 [rad/s^2]
  double min_position = -3.1;                                  ///< [min_position] [rad]
  double max_position = 3.1;             ///< [max_position] > min_position [rad]
  std::vector<double> initial_position;  ///< [initial_position] comma list; empty = all zero
  double start_tolerance = 1e-3;         ///< a first waypoint at time 0 may differ this much [rad]

  /// Reads the plugin keys above; throws std::invalid_argument on bad or unknown keys.
  static ExampleArmParams fromParameters(plugin::Parameters& p);
};

class ExampleArm final : public Arm {
 public:
  /// Throws std::invalid_argument naming the offending parameter and value.
  ExampleArm(const ExampleArmParams& params, const Clock& clock);

  ArmInfo info() const override { return info_; }
  void readState(JointState& out) override;
  CommandStatus commandPositions(const JointPositionCommand& command) override;
  CommandStatus commandVelocities(const JointVelocityCommand& command) override;
  CommandStatus commandTrajectory(const JointTrajectory& trajectory) override;
  void stop() override;
  ArmActivity activity() override;
  Fault fault() override;
  CommandStatus clearFault() override;

 private:
  void advanceTo(Timestamp now);
  void ramp(double dt, const std::vector<double>& target);
  void sampleTrajectory(double t);
  void checkLimits();
  bool atRest() const;
  CommandStatus acceptTrajectory(Timestamp now, Timestamp start,
                                 const std::vector<JointWaypoint>& points);

  const Clock& clock_;
  ExampleArmParams params_;
  ArmInfo info_;
  std::mutex mutex_;
  Timestamp last_{0};
  std::vector<double> position_;
  std::vector<double> velocity_;
  ArmActivity activity_ = ArmActivity::kIdle;
  Fault fault_;
  std::vector<double> velocity_target_;
  std::vector<double> zeros_;
  Timestamp expiry_{0};
  Timestamp trajectory_start_{0};
  std::vector<JointWaypoint> trajectory_;  // [0] is where the arm was when it was accepted
};

}  // namespace laserbt::drivers::example
