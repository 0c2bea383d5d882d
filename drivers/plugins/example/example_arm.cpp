#include "drivers/plugins/example/example_arm.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

namespace laserbt::drivers::example {
namespace {

bool allFinite(const std::vector<double>& v) {
  return std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
}

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

}  // namespace

ExampleArmParams ExampleArmParams::fromParameters(plugin::Parameters& p) {
  ExampleArmParams out;
  out.joints = static_cast<int>(p.getInt("joints", out.joints));
  out.velocity_timeout =
      fromSeconds(p.getDouble("velocity_timeout_s", toSeconds(out.velocity_timeout)));
  out.max_velocity = p.getDouble("max_velocity", out.max_velocity);
  out.max_acceleration = p.getDouble("max_acceleration", out.max_acceleration);
  out.min_position = p.getDouble("min_position", out.min_position);
  out.max_position = p.getDouble("max_position", out.max_position);
  out.initial_position = p.getDoubleList("initial_position", out.initial_position);
  return out;
}

ExampleArm::ExampleArm(const ExampleArmParams& params, const Clock& clock)
    : clock_(clock), params_(params) {
  if (params.joints < 1 || params.joints > 32) {
    throw std::invalid_argument("joints must be 1..32, got " + std::to_string(params.joints));
  }
  if (!(params.velocity_timeout > Duration{0})) {
    throw std::invalid_argument("velocity_timeout_s must be > 0, got " +
                                number(toSeconds(params.velocity_timeout)));
  }
  if (!(params.max_velocity > 0.0)) {
    throw std::invalid_argument("max_velocity must be > 0, got " + number(params.max_velocity));
  }
  if (!(params.max_acceleration > 0.0)) {
    throw std::invalid_argument("max_acceleration must be > 0, got " +
                                number(params.max_acceleration));
  }
  if (!(params.min_position < params.max_position)) {
    throw std::invalid_argument("min_position " + number(params.min_position) +
                                " must be below max_position " + number(params.max_position));
  }
  const auto n = static_cast<std::size_t>(params.joints);
  position_ =
      params.initial_position.empty() ? std::vector<double>(n, 0.0) : params.initial_position;
  if (position_.size() != n) {
    throw std::invalid_argument("initial_position has " + std::to_string(position_.size()) +
                                " values for " + std::to_string(n) + " joints");
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (!(position_[i] >= params.min_position && position_[i] <= params.max_position)) {
      throw std::invalid_argument("initial_position " + number(position_[i]) + " of joint " +
                                  std::to_string(i + 1) + " is outside the limits");
    }
  }
  velocity_.assign(n, 0.0);
  velocity_target_.assign(n, 0.0);
  zeros_.assign(n, 0.0);
  info_.name = "example:arm";
  for (std::size_t i = 0; i < n; ++i) info_.joint_names.push_back("joint_" + std::to_string(i + 1));
  info_.min_position.assign(n, params.min_position);
  info_.max_position.assign(n, params.max_position);
  info_.max_velocity.assign(n, params.max_velocity);
  info_.max_acceleration.assign(n, params.max_acceleration);
  info_.velocity_command_timeout = params.velocity_timeout;
  last_ = clock_.now();
}

// Moves every joint's velocity towards `target` at max_acceleration for `dt` seconds and
// integrates the position exactly (piecewise: a ramp, then constant velocity).
void ExampleArm::ramp(double dt, const std::vector<double>& target) {
  const double a = params_.max_acceleration;
  for (std::size_t i = 0; i < position_.size(); ++i) {
    const double v0 = velocity_[i];
    const double dv = target[i] - v0;
    const double t_ramp = std::abs(dv) / a;
    if (dt <= t_ramp) {
      const double v1 = v0 + std::copysign(a * dt, dv);
      position_[i] += 0.5 * (v0 + v1) * dt;
      velocity_[i] = v1;
    } else {
      position_[i] += 0.5 * (v0 + target[i]) * t_ramp + target[i] * (dt - t_ramp);
      velocity_[i] = target[i];
    }
  }
}

void ExampleArm::checkLimits() {
  for (std::size_t i = 0; i < position_.size(); ++i) {
    const bool low = position_[i] < params_.min_position;
    const bool high = position_[i] > params_.max_position;
    if (!low && !high) continue;
    const double limit = low ? params_.min_position : params_.max_position;
    fault_.code = FaultCode::kJointLimit;
    fault_.message = "joint '" + info_.joint_names[i] + "' reached its " +
                     (low ? "lower" : "upper") + " limit " + number(limit) + " rad";
    position_[i] = limit;
    std::fill(velocity_.begin(), velocity_.end(), 0.0);
    activity_ = ArmActivity::kFaulted;
    return;
  }
}

bool ExampleArm::atRest() const {
  return std::all_of(velocity_.begin(), velocity_.end(), [](double v) { return v == 0.0; });
}

void ExampleArm::sampleTrajectory(double t) {
  const auto& pts = trajectory_;
  if (t <= 0.0) {
    position_ = pts.front().position;
    std::fill(velocity_.begin(), velocity_.end(), 0.0);
    return;
  }
  std::size_t k = 1;
  while (k < pts.size() && toSeconds(pts[k].time_from_start) < t) ++k;
  const JointWaypoint& a = pts[k - 1];
  const JointWaypoint& b = pts[k];
  const double t0 = toSeconds(a.time_from_start);
  const double h = toSeconds(b.time_from_start) - t0;
  const double s = (t - t0) / h;
  const bool hermite = !a.velocity.empty() && !b.velocity.empty();
  for (std::size_t i = 0; i < position_.size(); ++i) {
    const double dp = b.position[i] - a.position[i];
    if (!hermite) {
      position_[i] = a.position[i] + s * dp;
      velocity_[i] = dp / h;
      continue;
    }
    // Cubic Hermite segment through both positions with both velocities.
    const double s2 = s * s;
    const double s3 = s2 * s;
    const double m0 = a.velocity[i] * h;
    const double m1 = b.velocity[i] * h;
    position_[i] = (2 * s3 - 3 * s2 + 1) * a.position[i] + (s3 - 2 * s2 + s) * m0 +
                   (-2 * s3 + 3 * s2) * b.position[i] + (s3 - s2) * m1;
    velocity_[i] = ((6 * s2 - 6 * s) * a.position[i] + (3 * s2 - 4 * s + 1) * m0 +
                    (-6 * s2 + 6 * s) * b.position[i] + (3 * s2 - 2 * s) * m1) /
                   h;
  }
}

void ExampleArm::advanceTo(Timestamp now) {
  if (now <= last_) return;
  switch (activity_) {
    case ArmActivity::kIdle:
    case ArmActivity::kFaulted:
      break;
    case ArmActivity::kVelocity: {
      const Timestamp until = std::min(now, expiry_);
      if (until > last_) {
        ramp(toSeconds(until - last_), velocity_target_);
        checkLimits();
        last_ = until;
        if (activity_ == ArmActivity::kFaulted) break;
      }
      if (now < expiry_) break;
      // The command expired: the watchdog decelerates the arm without anyone asking.
      activity_ = ArmActivity::kStopping;
      [[fallthrough]];
    }
    case ArmActivity::kStopping:
      ramp(toSeconds(now - last_), zeros_);
      checkLimits();
      if (activity_ == ArmActivity::kStopping && atRest()) activity_ = ArmActivity::kIdle;
      break;
    case ArmActivity::kTrajectory: {
      const double t = toSeconds(now - trajectory_start_);
      if (t >= toSeconds(trajectory_.back().time_from_start)) {
        position_ = trajectory_.back().position;
        std::fill(velocity_.begin(), velocity_.end(), 0.0);
        activity_ = ArmActivity::kIdle;
      } else {
        sampleTrajectory(t);
      }
      break;
    }
  }
  last_ = now;
}

void ExampleArm::readState(JointState& out) {
  std::lock_guard lock(mutex_);
  const Timestamp now = clock_.now();
  advanceTo(now);
  out.stamp = now;
  out.names = info_.joint_names;
  out.position = position_;
  out.velocity = velocity_;
  out.effort.assign(position_.size(), 0.0);
}

CommandStatus ExampleArm::commandVelocities(const JointVelocityCommand& command) {
  std::lock_guard lock(mutex_);
  const Timestamp now = clock_.now();
  advanceTo(now);
  if (activity_ == ArmActivity::kFaulted) return CommandStatus::kRejectedFault;
  if (command.velocity.size() != position_.size() || !allFinite(command.velocity) ||
      command.valid_for < Duration{0}) {
    return CommandStatus::kRejectedInvalid;
  }
  for (double v : command.velocity) {
    if (std::abs(v) > params_.max_velocity) return CommandStatus::kRejectedLimits;
  }
  const Duration timeout = params_.velocity_timeout;
  const Duration valid =
      command.valid_for == Duration{0} ? timeout : std::min(command.valid_for, timeout);
  const Timestamp expiry = std::min(command.stamp + valid, now + timeout);
  if (expiry <= now) return CommandStatus::kRejectedExpired;
  velocity_target_ = command.velocity;
  expiry_ = expiry;
  activity_ = ArmActivity::kVelocity;
  return CommandStatus::kAccepted;
}

CommandStatus ExampleArm::acceptTrajectory(Timestamp now, Timestamp start,
                                           const std::vector<JointWaypoint>& points) {
  if (activity_ == ArmActivity::kFaulted) return CommandStatus::kRejectedFault;
  const std::size_t n = position_.size();
  if (points.empty()) return CommandStatus::kRejectedInvalid;
  JointWaypoint here{Duration{0}, position_, velocity_};
  std::vector<JointWaypoint> pts;
  pts.reserve(points.size() + 1);
  pts.push_back(here);
  for (std::size_t k = 0; k < points.size(); ++k) {
    const JointWaypoint& w = points[k];
    if (w.position.size() != n || !allFinite(w.position) ||
        (!w.velocity.empty() && (w.velocity.size() != n || !allFinite(w.velocity)))) {
      return CommandStatus::kRejectedInvalid;
    }
    if (k == 0 && w.time_from_start == Duration{0}) {
      for (std::size_t i = 0; i < n; ++i) {
        if (std::abs(w.position[i] - position_[i]) > params_.start_tolerance) {
          return CommandStatus::kRejectedLimits;
        }
      }
      continue;  // it is the start point
    }
    if (w.time_from_start <= pts.back().time_from_start) return CommandStatus::kRejectedInvalid;
    const double h = toSeconds(w.time_from_start - pts.back().time_from_start);
    for (std::size_t i = 0; i < n; ++i) {
      if (w.position[i] < params_.min_position || w.position[i] > params_.max_position) {
        return CommandStatus::kRejectedLimits;
      }
      const double speed = std::abs(w.position[i] - pts.back().position[i]) / h;
      if (speed > params_.max_velocity * (1.0 + 1e-9)) return CommandStatus::kRejectedLimits;
      if (!w.velocity.empty() && std::abs(w.velocity[i]) > params_.max_velocity) {
        return CommandStatus::kRejectedLimits;
      }
    }
    pts.push_back(w);
  }
  if (pts.size() < 2) {  // only a start point: nothing to do but hold
    activity_ = ArmActivity::kIdle;
    std::fill(velocity_.begin(), velocity_.end(), 0.0);
    return CommandStatus::kAccepted;
  }
  trajectory_ = std::move(pts);
  trajectory_start_ = std::max(start, now);
  activity_ = ArmActivity::kTrajectory;
  return CommandStatus::kAccepted;
}

CommandStatus ExampleArm::commandTrajectory(const JointTrajectory& trajectory) {
  std::lock_guard lock(mutex_);
  const Timestamp now = clock_.now();
  advanceTo(now);
  return acceptTrajectory(now, trajectory.start, trajectory.points);
}

CommandStatus ExampleArm::commandPositions(const JointPositionCommand& command) {
  std::lock_guard lock(mutex_);
  const Timestamp now = clock_.now();
  advanceTo(now);
  if (command.move_time <= Duration{0}) {
    return activity_ == ArmActivity::kFaulted ? CommandStatus::kRejectedFault
                                              : CommandStatus::kRejectedInvalid;
  }
  return acceptTrajectory(now, now, {JointWaypoint{command.move_time, command.position, {}}});
}

void ExampleArm::stop() {
  std::lock_guard lock(mutex_);
  advanceTo(clock_.now());
  if (activity_ == ArmActivity::kIdle || activity_ == ArmActivity::kFaulted) return;
  activity_ = atRest() ? ArmActivity::kIdle : ArmActivity::kStopping;
}

ArmActivity ExampleArm::activity() {
  std::lock_guard lock(mutex_);
  advanceTo(clock_.now());
  return activity_;
}

Fault ExampleArm::fault() {
  std::lock_guard lock(mutex_);
  advanceTo(clock_.now());
  return fault_;
}

CommandStatus ExampleArm::clearFault() {
  std::lock_guard lock(mutex_);
  advanceTo(clock_.now());
  if (activity_ == ArmActivity::kFaulted) activity_ = ArmActivity::kIdle;
  fault_ = Fault{};
  return CommandStatus::kAccepted;
}

}  // namespace laserbt::drivers::example
