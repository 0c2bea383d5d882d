#include "drivers/sim/world/sim_gripper.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace laserbt::drivers::sim::world {

SimGripper::SimGripper(const Clock& clock, SimGripperParams params, SimObjects& objects,
                       std::function<Eigen::Isometry3d()> tool_pose)
    : clock_(clock), p_(std::move(params)), objects_(objects), tool_pose_(std::move(tool_pose)) {
  if (!(p_.info.max_opening > 0.0)) {
    throw std::invalid_argument("SimGripper: max_opening must be > 0, got " +
                                std::to_string(p_.info.max_opening));
  }
  if (!(p_.speed > 0.0)) {
    throw std::invalid_argument("SimGripper: speed must be > 0, got " + std::to_string(p_.speed));
  }
  if (p_.max_substep <= Duration{0}) {
    throw std::invalid_argument("SimGripper: max_substep must be > 0");
  }
  if (p_.initial_opening > p_.info.max_opening) {
    throw std::invalid_argument("SimGripper: initial_opening " +
                                std::to_string(p_.initial_opening) + " exceeds max_opening " +
                                std::to_string(p_.info.max_opening));
  }
  if (!tool_pose_) throw std::invalid_argument("SimGripper: tool_pose function is empty");
  opening_ = p_.initial_opening < 0.0 ? p_.info.max_opening : p_.initial_opening;
  target_ = opening_;
  last_ = clock.now();
}

void SimGripper::advanceLocked(Timestamp now) {
  while (last_ < now) {
    const Timestamp next = std::min(now, last_ + p_.max_substep);
    const double dt = toSeconds(next - last_);
    last_ = next;
    if (fault_.active() || holding_ || opening_ == target_) continue;
    if (closing_) {
      if (stop_at_ <= 0.0) {
        // Nothing caught yet: something may have come between the jaws meanwhile.
        if (auto c = objects_.between(tool_pose_(), opening_, p_.jaws)) {
          stop_at_ = c->width;
          caught_ = c->object;
        }
      }
      opening_ = std::max(std::max(target_, stop_at_), opening_ - p_.speed * dt);
      if (stop_at_ > 0.0 && opening_ <= stop_at_) {
        opening_ = stop_at_;
        holding_ = true;
        objects_.attach(caught_, tool_pose_());
      }
    } else {
      opening_ = std::min(target_, opening_ + p_.speed * dt);
    }
  }
}

void SimGripper::step(Timestamp now) {
  std::lock_guard lock(mutex_);
  advanceLocked(now);
}

void SimGripper::injectFault(FaultCode code, const std::string& message) {
  if (code == FaultCode::kNone) return;
  std::lock_guard lock(mutex_);
  advanceLocked(clock_.now());
  fault_ = {code, message};
}

double SimGripper::opening() {
  std::lock_guard lock(mutex_);
  advanceLocked(clock_.now());
  return opening_;
}

GripperInfo SimGripper::info() const { return p_.info; }

CommandStatus SimGripper::open() {
  std::lock_guard lock(mutex_);
  advanceLocked(clock_.now());
  if (fault_.active()) return CommandStatus::kRejectedFault;
  if (holding_) objects_.release();
  closing_ = false;
  holding_ = false;
  stop_at_ = 0.0;
  effort_ = 0.0;
  target_ = p_.info.max_opening;
  return CommandStatus::kAccepted;
}

CommandStatus SimGripper::close(double effort) {
  std::lock_guard lock(mutex_);
  advanceLocked(clock_.now());
  if (fault_.active()) return CommandStatus::kRejectedFault;
  if (!(effort >= 0.0 && effort <= 1.0)) return CommandStatus::kRejectedInvalid;
  effort_ = effort;
  if (closing_) return CommandStatus::kAccepted;  // already closing or holding: new effort
  closing_ = true;
  target_ = 0.0;
  stop_at_ = 0.0;
  return CommandStatus::kAccepted;
}

GripperState SimGripper::state() {
  std::lock_guard lock(mutex_);
  advanceLocked(clock_.now());
  GripperState s;
  s.stamp = last_;
  s.position = opening_;
  s.holding = holding_;
  s.effort = holding_ ? effort_ : 0.0;
  return s;
}

Fault SimGripper::fault() {
  std::lock_guard lock(mutex_);
  return fault_;
}

CommandStatus SimGripper::clearFault() {
  std::lock_guard lock(mutex_);
  advanceLocked(clock_.now());
  fault_ = {};
  return CommandStatus::kAccepted;
}

}  // namespace laserbt::drivers::sim::world
