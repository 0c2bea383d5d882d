#pragma once
// The gripper interface: a 1-DOF gripper (the paper's beak gripper) opened or closed as a
// discrete action.

#include <string>

#include "drivers/device_status.h"
#include "drivers/types.h"

namespace laserbt::drivers {

/// Constant facts about a gripper.
struct GripperInfo {
  std::string name;           ///< driver-chosen, for logs
  double max_opening = 0.08;  ///< opening when fully open [m]
};

/// A 1-DOF gripper.
///
/// Contract: open() and close() start the motion and return at once; the state reports the
/// progress (GripperState::position, ::effort, ::holding). A new command replaces the old
/// one. While faulted, open()/close() return kRejectedFault. No method throws; all methods
/// may be called from any thread.
class Gripper {
 public:
  virtual ~Gripper() = default;
  virtual GripperInfo info() const = 0;
  virtual CommandStatus open() = 0;
  /// Closes with `effort`, normalised 0..1 of the gripper's maximum force (outside 0..1 or
  /// NaN: kRejectedInvalid). The jaws stop on an object and hold it with that effort.
  virtual CommandStatus close(double effort) = 0;
  /// The state now (stamp on the gripper's Clock).
  virtual GripperState state() = 0;
  /// The current fault (code kNone when healthy).
  virtual Fault fault() = 0;
  /// As Arm::clearFault().
  virtual CommandStatus clearFault() = 0;
};

}  // namespace laserbt::drivers
