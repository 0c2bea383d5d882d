#pragma once
// The example plugin's gripper: jaws that move at a constant speed on the Clock it is given and
// stop on a simulated object of fixed width (state brought up to date lazily on every call).

#include <mutex>

#include "drivers/gripper.h"
#include "drivers/plugin_params.h"

namespace laserbt::drivers::example {

/// Parameters (plugin keys in brackets).
struct ExampleGripperParams {
  double max_opening = 0.08;  ///< [max_opening] > 0 [m]
  double speed = 0.05;        ///< [speed] jaw opening speed, > 0 [m/s]
  /// [object_width] width of an object between the jaws [m]; 0 = none, the jaws close fully.
  double object_width = 0.0;

  static ExampleGripperParams fromParameters(plugin::Parameters& p);
};

class ExampleGripper final : public Gripper {
 public:
  /// Starts fully open. Throws std::invalid_argument naming the offending parameter.
  ExampleGripper(const ExampleGripperParams& params, const Clock& clock);
  GripperInfo info() const override { return info_; }
  CommandStatus open() override;
  CommandStatus close(double effort) override;
  GripperState state() override;
  Fault fault() override { return Fault{}; }  // this gripper never faults
  CommandStatus clearFault() override { return CommandStatus::kAccepted; }

 private:
  void advanceTo(Timestamp now);

  const Clock& clock_;
  ExampleGripperParams params_;
  GripperInfo info_;
  std::mutex mutex_;
  Timestamp last_{0};
  double position_ = 0.0;
  double target_ = 0.0;
  double effort_ = 0.0;
  bool closing_ = false;
};

}  // namespace laserbt::drivers::example
