#pragma once
// A simulated 1-DOF beak gripper honouring drivers::Gripper on simulated time.
//
// The jaws move at `speed` between 0 and max_opening. close() looks for a part between the
// jaws (SimObjects::between, at the tool pose given by `tool_pose`); the jaws stop when the
// opening reaches that part's width, the gripper reports holding and the object follows the
// tool (SimObjects::attach) until open() releases it (it drops to rest at once). An object
// that enters the jaws while they close is caught as well. Stepping as SimArm: the state
// advances to clock.now() on step() and on every call. Thread-safe (one mutex).

#include <chrono>
#include <functional>
#include <mutex>

#include "core/clock.h"
#include "drivers/gripper.h"
#include "drivers/sim/world/sim_objects.h"

namespace laserbt::drivers::sim::world {

/// Parameters of SimGripper. Defaults: 0.08 m opening, 0.1 m/s jaws, starts open.
struct SimGripperParams {
  GripperInfo info{"sim_gripper", 0.08};
  double speed = 0.1;                                   ///< jaw opening speed [m/s], > 0
  double initial_opening = -1.0;                        ///< [m]; < 0 = fully open
  JawGeometry jaws;                                     ///< used to decide what is between the jaws
  Duration max_substep = std::chrono::milliseconds(1);  ///< integration step, > 0
};

class SimGripper final : public Gripper {
 public:
  /// `objects` and `tool_pose` (X_BaseTool now) must outlive the gripper. Throws
  /// std::invalid_argument on a non-positive opening, speed or substep, or an initial opening
  /// above max_opening (the message gives the value).
  SimGripper(const Clock& clock, SimGripperParams params, SimObjects& objects,
             std::function<Eigen::Isometry3d()> tool_pose);

  /// Advances to `now`.
  void step(Timestamp now);
  /// Faults the gripper (kOverload, kCommunication, ...): the jaws stop where they are.
  void injectFault(FaultCode code, const std::string& message);
  /// Current opening between the jaws [m] (for rendering the jaws).
  double opening();

  GripperInfo info() const override;
  CommandStatus open() override;
  CommandStatus close(double effort) override;
  GripperState state() override;
  Fault fault() override;
  CommandStatus clearFault() override;

 private:
  void advanceLocked(Timestamp now);

  const Clock& clock_;
  SimGripperParams p_;
  SimObjects& objects_;
  std::function<Eigen::Isometry3d()> tool_pose_;
  Timestamp last_{0};
  double opening_ = 0.0;
  double target_ = 0.0;
  double effort_ = 0.0;  // commanded effort while closing
  bool closing_ = false;
  bool holding_ = false;
  double stop_at_ = 0.0;  // opening at which the jaws meet the caught part
  int caught_ = -1;       // object the closing jaws are about to hold
  Fault fault_;
  std::mutex mutex_;
};

}  // namespace laserbt::drivers::sim::world
