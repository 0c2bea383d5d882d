#include "motion/trajectory.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace laserbt::motion {

Trajectory Trajectory::fromPath(const std::vector<JointVector>& waypoints,
                                const JointVector& max_velocity,
                                const JointVector& max_acceleration) {
  if (waypoints.empty()) throw std::invalid_argument("Trajectory::fromPath: empty path");
  for (int i = 0; i < kArmDof; ++i) {
    if (!(max_velocity[i] > 0.0) || !(max_acceleration[i] > 0.0)) {
      throw std::invalid_argument("Trajectory::fromPath: joint " + std::to_string(i + 1) +
                                  " needs positive limits, got velocity " +
                                  std::to_string(max_velocity[i]) + " rad/s, acceleration " +
                                  std::to_string(max_acceleration[i]) + " rad/s^2");
    }
  }
  Trajectory traj;
  traj.waypoints_.push_back(waypoints.front());
  for (std::size_t i = 1; i < waypoints.size(); ++i) {
    if ((waypoints[i] - traj.waypoints_.back()).cwiseAbs().maxCoeff() > 1e-12) {
      traj.waypoints_.push_back(waypoints[i]);
    }
  }
  double t = 0.0;
  for (std::size_t k = 0; k + 1 < traj.waypoints_.size(); ++k) {
    const JointVector d = (traj.waypoints_[k + 1] - traj.waypoints_[k]).cwiseAbs();
    // Path speed and acceleration limits (segment fractions per second) from the joint limits.
    double V = std::numeric_limits<double>::infinity(), A = V;
    for (int i = 0; i < kArmDof; ++i) {
      if (d[i] <= 0.0) continue;
      V = std::min(V, max_velocity[i] / d[i]);
      A = std::min(A, max_acceleration[i] / d[i]);
    }
    const int seg = static_cast<int>(k);
    traj.segment_deceleration_.push_back(A);
    if (V * V / A >= 1.0) {  // triangular: the peak speed is never reached
      const double ta = std::sqrt(1.0 / A);
      traj.phases_.push_back({t, ta, 0.0, 0.0, A, seg});
      traj.phases_.push_back({t + ta, ta, 0.5, A * ta, -A, seg});
      t += 2.0 * ta;
    } else {
      const double ta = V / A;
      const double sa = 0.5 * V * ta;
      const double tc = (1.0 - 2.0 * sa) / V;
      traj.phases_.push_back({t, ta, 0.0, 0.0, A, seg});
      traj.phases_.push_back({t + ta, tc, sa, V, 0.0, seg});
      traj.phases_.push_back({t + ta + tc, ta, 1.0 - sa, V, -A, seg});
      t += 2.0 * ta + tc;
    }
  }
  traj.duration_ = t;
  return traj;
}

TrajectorySample Trajectory::sample(double time) const {
  TrajectorySample out;
  out.time = std::clamp(time, 0.0, duration_);
  if (waypoints_.empty()) return out;
  if (phases_.empty() || time >= duration_) {
    out.position = waypoints_.back();
    if (!phases_.empty()) {
      // the end of a stopped trajectory may lie inside a segment
      const Phase& p = phases_.back();
      const double s = p.s0 + p.v0 * p.duration + 0.5 * p.a * p.duration * p.duration;
      out.position = waypoints_[p.segment] +
                     std::clamp(s, 0.0, 1.0) * (waypoints_[p.segment + 1] - waypoints_[p.segment]);
    }
    return out;
  }
  if (time <= 0.0) {
    out.position = waypoints_.front();
    return out;
  }
  const auto it = std::upper_bound(phases_.begin(), phases_.end(), time,
                                   [](double t, const Phase& p) { return t < p.t0; });
  const Phase& p = *(it - 1);
  const double tau = std::min(time - p.t0, p.duration);
  const double s = std::clamp(p.s0 + p.v0 * tau + 0.5 * p.a * tau * tau, 0.0, 1.0);
  const double v = p.v0 + p.a * tau;
  const JointVector d = waypoints_[p.segment + 1] - waypoints_[p.segment];
  out.position = waypoints_[p.segment] + s * d;
  out.velocity = v * d;
  out.acceleration = p.a * d;
  return out;
}

Trajectory Trajectory::stoppedAt(double time) const {
  if (phases_.empty() || time >= duration_) return *this;
  time = std::max(time, 0.0);
  const auto it = std::upper_bound(phases_.begin(), phases_.end(), time,
                                   [](double t, const Phase& p) { return t < p.t0; });
  const std::size_t index = static_cast<std::size_t>(it - phases_.begin()) - 1;
  const Phase& p = phases_[index];
  const double tau = time - p.t0;
  const double s = p.s0 + p.v0 * tau + 0.5 * p.a * tau * tau;
  const double v = p.v0 + p.a * tau;
  Trajectory out;
  out.waypoints_ = waypoints_;
  out.segment_deceleration_ = segment_deceleration_;
  out.phases_.assign(phases_.begin(), phases_.begin() + static_cast<std::ptrdiff_t>(index));
  if (tau > 0.0) out.phases_.push_back({p.t0, tau, p.s0, p.v0, p.a, p.segment});
  const double A = segment_deceleration_[p.segment];
  const double t_stop = v > 0.0 ? v / A : 0.0;
  out.phases_.push_back({time, t_stop, s, v, -A, p.segment});
  out.duration_ = time + t_stop;
  return out;
}

}  // namespace laserbt::motion
