#include "drivers/plugins/example/example_gripper.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace laserbt::drivers::example {

ExampleGripperParams ExampleGripperParams::fromParameters(plugin::Parameters& p) {
  ExampleGripperParams out;
  out.max_opening = p.getDouble("max_opening", out.max_opening);
  out.speed = p.getDouble("speed", out.speed);
  out.object_width = p.getDouble("object_width", out.object_width);
  return out;
}

ExampleGripper::ExampleGripper(const ExampleGripperParams& params, const Clock& clock)
    : clock_(clock), params_(params) {
  if (!(params.max_opening > 0.0)) {
    throw std::invalid_argument("max_opening must be > 0, got " +
                                std::to_string(params.max_opening));
  }
  if (!(params.speed > 0.0)) {
    throw std::invalid_argument("speed must be > 0, got " + std::to_string(params.speed));
  }
  if (!(params.object_width >= 0.0 && params.object_width < params.max_opening)) {
    throw std::invalid_argument("object_width must be in [0, max_opening), got " +
                                std::to_string(params.object_width));
  }
  info_.name = "example:gripper";
  info_.max_opening = params.max_opening;
  position_ = target_ = params.max_opening;
  last_ = clock_.now();
}

void ExampleGripper::advanceTo(Timestamp now) {
  if (now <= last_) return;
  const double step = params_.speed * toSeconds(now - last_);
  // Closing stops on the object, if there is one.
  const double goal = closing_ ? std::max(target_, params_.object_width) : target_;
  position_ =
      position_ < goal ? std::min(goal, position_ + step) : std::max(goal, position_ - step);
  last_ = now;
}

CommandStatus ExampleGripper::open() {
  std::lock_guard lock(mutex_);
  advanceTo(clock_.now());
  target_ = params_.max_opening;
  closing_ = false;
  effort_ = 0.0;
  return CommandStatus::kAccepted;
}

CommandStatus ExampleGripper::close(double effort) {
  if (!(effort >= 0.0 && effort <= 1.0)) return CommandStatus::kRejectedInvalid;
  std::lock_guard lock(mutex_);
  advanceTo(clock_.now());
  target_ = 0.0;
  closing_ = true;
  effort_ = effort;
  return CommandStatus::kAccepted;
}

GripperState ExampleGripper::state() {
  std::lock_guard lock(mutex_);
  const Timestamp now = clock_.now();
  advanceTo(now);
  GripperState s;
  s.stamp = now;
  s.position = position_;
  s.holding = closing_ && params_.object_width > 0.0 && position_ <= params_.object_width;
  s.effort = s.holding ? effort_ : 0.0;
  return s;
}

}  // namespace laserbt::drivers::example
