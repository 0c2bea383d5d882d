#include "bt_nodes/laser/trajectory_execution.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace laserbt::laser {
namespace {

std::vector<double> toVector(const motion::JointVector& v) {
  return {v.data(), v.data() + v.size()};
}

}  // namespace

TrajectoryExecution::TrajectoryExecution(drivers::Arm& arm, const Clock& clock,
                                         TrajectoryExecutionParams params)
    : arm_(arm), clock_(clock), params_(params) {
  if (params_.sample_period <= Duration{0}) {
    throw std::invalid_argument("trajectory sample period must be positive, not " +
                                std::to_string(params_.sample_period.count()) + " ns");
  }
  const auto joints = arm_.info().joint_names.size();
  if (joints != static_cast<std::size_t>(motion::kArmDof)) {
    throw std::invalid_argument("the arm driver has " + std::to_string(joints) +
                                " joints; the planner plans " + std::to_string(motion::kArmDof));
  }
}

drivers::JointTrajectory TrajectoryExecution::sampled(const motion::Trajectory& t, Timestamp start,
                                                      double from) const {
  drivers::JointTrajectory out;
  out.start = start;
  const double period = toSeconds(params_.sample_period);
  const double span = t.duration() - from;
  const int steps = std::max(1, static_cast<int>(std::ceil(span / period - 1e-9)));
  for (int i = 0; i <= steps; ++i) {
    const double time = i == steps ? t.duration() : from + i * period;
    const motion::TrajectorySample s = t.sample(time);
    drivers::JointWaypoint w;
    w.time_from_start = fromSeconds(time - from);
    w.position = toVector(s.position);
    w.velocity = toVector(s.velocity);
    out.points.push_back(std::move(w));
  }
  return out;
}

drivers::CommandStatus TrajectoryExecution::start(const motion::Trajectory& trajectory) {
  active_.reset();
  if (trajectory.empty()) return drivers::CommandStatus::kRejectedInvalid;
  const Timestamp now = clock_.now();
  const drivers::CommandStatus status = arm_.commandTrajectory(sampled(trajectory, now, 0.0));
  if (status == drivers::CommandStatus::kAccepted) {
    active_ = trajectory;
    started_ = now;
  }
  return status;
}

void TrajectoryExecution::stop() {
  if (!active_) return;
  const double t = elapsed();
  if (t < active_->duration()) {
    const motion::Trajectory stopping = active_->stoppedAt(t);
    const Timestamp now = clock_.now();
    if (arm_.commandTrajectory(sampled(stopping, now, t)) == drivers::CommandStatus::kAccepted) {
      // Keep the time base: the stopping motion continues from the same instant.
      active_ = stopping;
      return;
    }
  }
  arm_.stop();
  active_.reset();
}

bool TrajectoryExecution::running() const { return active_ && elapsed() < active_->duration(); }

double TrajectoryExecution::elapsed() const {
  return active_ ? toSeconds(clock_.now() - started_) : 0.0;
}

}  // namespace laserbt::laser
