#include "motion/twist_controller.h"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace laserbt::motion {
namespace {
using Matrix6 = Eigen::Matrix<double, 6, 6>;
using Vector6 = Eigen::Matrix<double, 6, 1>;

Eigen::Vector3d clampNorm(const Eigen::Vector3d& v, double max) {
  const double n = v.norm();
  return n > max ? Eigen::Vector3d(v * (max / n)) : v;
}
}  // namespace

TwistController::TwistController(const RobotModel& model, const CollisionWorld* world,
                                 TwistControllerParams params)
    : model_(model), world_(world), params_(params) {
  const auto& p = params_;
  auto fail = [](const std::string& what) {
    throw std::invalid_argument("TwistController: " + what);
  };
  if (!(p.watchdog_timeout > 0.0))
    fail("watchdog_timeout must be > 0, got " + std::to_string(p.watchdog_timeout));
  if (!(p.nominal_period > 0.0))
    fail("nominal_period must be > 0, got " + std::to_string(p.nominal_period));
  if (!(p.singularity_slowdown_threshold >= 1.0) ||
      !(p.singularity_halt_threshold > p.singularity_slowdown_threshold)) {
    fail("need 1 <= singularity_slowdown_threshold < singularity_halt_threshold, got " +
         std::to_string(p.singularity_slowdown_threshold) + " and " +
         std::to_string(p.singularity_halt_threshold));
  }
  if (!(p.joint_limit_margin > p.joint_limit_stop) || p.joint_limit_stop < 0.0) {
    fail("need 0 <= joint_limit_stop < joint_limit_margin, got " +
         std::to_string(p.joint_limit_stop) + " and " + std::to_string(p.joint_limit_margin));
  }
  if (!(p.collision_slowdown_distance > p.collision_stop_distance)) {
    fail("need collision_stop_distance < collision_slowdown_distance, got " +
         std::to_string(p.collision_stop_distance) + " and " +
         std::to_string(p.collision_slowdown_distance));
  }
  if (!(p.velocity_scale > 0.0 && p.velocity_scale <= 1.0) ||
      !(p.acceleration_scale > 0.0 && p.acceleration_scale <= 1.0)) {
    fail("velocity_scale and acceleration_scale must be in (0, 1], got " +
         std::to_string(p.velocity_scale) + " and " + std::to_string(p.acceleration_scale));
  }
}

void TwistController::setCommand(const TwistCommand& command) {
  command_ = command;
  has_command_ = true;
}

void TwistController::clearCommand() { has_command_ = false; }

void TwistController::reset(const JointVector& velocity) {
  last_velocity_ = velocity;
  stepped_ = false;
}

double TwistController::conditionNumber(const Jacobian& J) const {
  const Eigen::SelfAdjointEigenSolver<Matrix6> es(J * J.transpose(), Eigen::EigenvaluesOnly);
  const double lo = es.eigenvalues()(0), hi = es.eigenvalues()(5);
  return lo > 0.0 ? std::sqrt(hi / lo) : std::numeric_limits<double>::infinity();
}

TwistStepResult TwistController::step(Timestamp now, const JointVector& q) {
  const auto& p = params_;
  TwistStepResult out;
  double dt = stepped_ ? toSeconds(now - last_step_) : p.nominal_period;
  dt = std::clamp(dt, 0.0, 2.0 * p.nominal_period);
  last_step_ = now;
  stepped_ = true;

  Eigen::Isometry3d X;
  Jacobian J;
  model_.toolPoseAndJacobian(q, X, J);

  // 1. The commanded twist in the base frame, or zero when stale.
  Vector6 twist = Vector6::Zero();
  const bool fresh = has_command_ && toSeconds(now - command_.stamp) <= p.watchdog_timeout;
  if (fresh) {
    const Eigen::Matrix3d& R = X.linear();
    const Eigen::Vector3d v = command_.linear_frame == TwistFrame::kTool
                                  ? Eigen::Vector3d(R * command_.linear)
                                  : command_.linear;
    const Eigen::Vector3d w = command_.angular_frame == TwistFrame::kTool
                                  ? Eigen::Vector3d(R * command_.angular)
                                  : command_.angular;
    twist.head<3>() = clampNorm(v, p.max_linear_speed);
    twist.tail<3>() = clampNorm(w, p.max_angular_speed);
  } else {
    out.limits |= kTwistWatchdog;
  }

  // 2. Damped least squares, damping growing with the condition number.
  const Eigen::SelfAdjointEigenSolver<Matrix6> es(J * J.transpose());
  const Vector6 lambda = es.eigenvalues();
  out.condition_number =
      lambda(0) > 0.0 ? std::sqrt(lambda(5) / lambda(0)) : std::numeric_limits<double>::infinity();
  const double band = (out.condition_number - p.singularity_slowdown_threshold) /
                      (p.singularity_halt_threshold - p.singularity_slowdown_threshold);
  const double damping2 = std::pow(p.damping, 2) * lambda(5) * std::clamp(band, 0.0, 1.0);
  const Matrix6& U = es.eigenvectors();
  const Vector6 inv = (lambda.array() + damping2).max(1e-12).inverse().matrix();
  JointVector qd = J.transpose() * (U * inv.asDiagonal() * (U.transpose() * twist));

  double scale = 1.0;
  const double speed = qd.norm();
  if (speed > 1e-12) {
    // 3. Singularity: slow down between the thresholds, halt beyond, when moving towards it.
    if (band > 0.0) {
      const JointVector ahead = q + qd * (0.01 / speed);
      if (conditionNumber(model_.jacobian(ahead)) > out.condition_number) {
        const double s = std::clamp(1.0 - band, 0.0, 1.0);
        scale = std::min(scale, s);
        out.limits |= s > 0.0 ? kTwistSingularity : (kTwistSingularity | kTwistSingularityHalt);
      }
    }
    // 4. Joint limits: slow down inside the margin, keep able to stop before the limit.
    const JointVector amax = model_.maxAccelerations() * p.acceleration_scale;
    for (int i = 0; i < kArmDof; ++i) {
      if (qd[i] == 0.0) continue;
      const double d =
          qd[i] > 0.0 ? model_.upperLimits()[i] - q[i] : q[i] - model_.lowerLimits()[i];
      double s = 1.0;
      if (d <= p.joint_limit_stop) {
        s = 0.0;
      } else {
        if (d < p.joint_limit_margin)
          s = (d - p.joint_limit_stop) / (p.joint_limit_margin - p.joint_limit_stop);
        s = std::min(s, std::sqrt(2.0 * amax[i] * (d - p.joint_limit_stop)) / std::abs(qd[i]));
      }
      if (s < 1.0) {
        scale = std::min(scale, s);
        out.limits |= kTwistJointLimit;
      }
    }
    // 5. Obstacles: slow down when approaching, zero at the stop distance.
    out.obstacle_distance = p.collision_slowdown_distance;
    if (world_ != nullptr) {
      DistanceResult nearest;
      out.obstacle_distance = world_->distance(q, p.collision_slowdown_distance, &nearest);
      if (out.obstacle_distance < p.collision_slowdown_distance && nearest.robot_link >= 0) {
        Eigen::Vector3d v = model_.pointJacobian(q, nearest.robot_link, nearest.robot_point) * qd;
        if (nearest.other_link >= 0) {
          v -= model_.pointJacobian(q, nearest.other_link, nearest.other_point) * qd;
        }
        const Eigen::Vector3d n = nearest.robot_point - nearest.other_point;
        const bool approaching = out.obstacle_distance <= 0.0 || n.dot(v) < 0.0;
        if (approaching) {
          const double s =
              std::clamp((out.obstacle_distance - p.collision_stop_distance) /
                             (p.collision_slowdown_distance - p.collision_stop_distance),
                         0.0, 1.0);
          scale = std::min(scale, s);
          out.limits |= kTwistCollision;
        }
      }
    }
    qd *= scale;
    // 6. Joint velocity limits, scaling the whole vector to keep the direction.
    const JointVector vmax = model_.maxVelocities() * p.velocity_scale;
    const double over = (qd.cwiseAbs().array() / vmax.array()).maxCoeff();
    if (over > 1.0) {
      qd /= over;
      scale /= over;
      out.limits |= kTwistVelocityLimit;
    }
  } else {
    qd.setZero();
  }
  out.scale = fresh ? scale : 0.0;

  // 7. Acceleration limits: move from the last command towards the target along a straight
  // line in joint-velocity space, as far as every joint's limit allows this step.
  const JointVector delta = qd - last_velocity_;
  const JointVector amax = model_.maxAccelerations() * p.acceleration_scale;
  double alpha = 1.0;
  for (int i = 0; i < kArmDof; ++i) {
    const double need = std::abs(delta[i]);
    if (need > amax[i] * dt) alpha = std::min(alpha, amax[i] * dt / need);
  }
  if (alpha < 1.0) out.limits |= kTwistAccelerationLimit;
  out.velocity = last_velocity_ + alpha * delta;
  last_velocity_ = out.velocity;
  return out;
}

}  // namespace laserbt::motion
