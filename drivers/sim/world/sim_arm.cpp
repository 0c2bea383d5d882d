#include "drivers/sim/world/sim_arm.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace laserbt::drivers::sim::world {
namespace {

bool allFinite(const std::vector<double>& v) {
  return std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
}

void require(bool ok, const std::string& message) {
  if (!ok) throw std::invalid_argument("SimArm: " + message);
}

}  // namespace

// A trajectory with absolute knot times; cubic Hermite between knots.
struct Knot {
  double t = 0.0;  // [s] on the clock
  std::vector<double> q;
  std::vector<double> v;
};

struct SimArm::State {
  SimArmParams p;
  std::size_t n = 0;
  double tau = 0.05;
  Timestamp last{0};
  std::vector<double> q, v, v_des, q_ref, v_ref, a_ref;
  ArmActivity activity = ArmActivity::kIdle;
  Fault fault;
  bool estop = false;
  // velocity mode
  std::vector<double> v_cmd;
  Timestamp expiry{0};
  // trajectory mode
  std::vector<Knot> knots;

  void sample(double t) {
    if (t <= knots.front().t) {
      q_ref = knots.front().q;
      std::fill(v_ref.begin(), v_ref.end(), 0.0);
      std::fill(a_ref.begin(), a_ref.end(), 0.0);
      return;
    }
    if (t >= knots.back().t) {
      q_ref = knots.back().q;
      std::fill(v_ref.begin(), v_ref.end(), 0.0);
      std::fill(a_ref.begin(), a_ref.end(), 0.0);
      return;
    }
    std::size_t k = 1;
    while (knots[k].t < t) ++k;
    const Knot& a = knots[k - 1];
    const Knot& b = knots[k];
    const double h = b.t - a.t;
    const double s = (t - a.t) / h;
    const double s2 = s * s, s3 = s2 * s;
    const double h00 = 2 * s3 - 3 * s2 + 1, h10 = s3 - 2 * s2 + s, h01 = -2 * s3 + 3 * s2,
                 h11 = s3 - s2;
    const double d00 = (6 * s2 - 6 * s) / h, d10 = 3 * s2 - 4 * s + 1, d01 = (-6 * s2 + 6 * s) / h,
                 d11 = 3 * s2 - 2 * s;
    const double e00 = (12 * s - 6) / (h * h), e10 = (6 * s - 4) / h, e01 = (6 - 12 * s) / (h * h),
                 e11 = (6 * s - 2) / h;
    for (std::size_t i = 0; i < n; ++i) {
      q_ref[i] = h00 * a.q[i] + h10 * h * a.v[i] + h01 * b.q[i] + h11 * h * b.v[i];
      v_ref[i] = d00 * a.q[i] + d10 * a.v[i] + d01 * b.q[i] + d11 * b.v[i];
      a_ref[i] = e00 * a.q[i] + e10 * a.v[i] + e01 * b.q[i] + e11 * b.v[i];
    }
  }

  void enterFault(FaultCode code, const std::string& message) {
    fault = {code, message};
    activity = ArmActivity::kFaulted;
  }

  void substep(Timestamp now, double dt) {
    const ArmInfo& info = p.info;
    const double t = toSeconds(now);
    if (activity == ArmActivity::kVelocity && now >= expiry) activity = ArmActivity::kStopping;
    switch (activity) {
      case ArmActivity::kIdle:
        std::fill(v.begin(), v.end(), 0.0);
        return;
      case ArmActivity::kVelocity:
        v_des = v_cmd;
        break;
      case ArmActivity::kTrajectory:
        sample(t);
        for (std::size_t i = 0; i < n; ++i)
          v_des[i] = v_ref[i] + tau * a_ref[i] + (q_ref[i] - q[i]) / (4 * tau);
        break;
      case ArmActivity::kStopping:
      case ArmActivity::kFaulted:
        std::fill(v_des.begin(), v_des.end(), 0.0);
        break;
    }
    bool at_rest = true;
    for (std::size_t i = 0; i < n; ++i) {
      const double a_max = info.max_acceleration[i];
      const double a = std::clamp((v_des[i] - v[i]) / tau, -a_max, a_max);
      v[i] = std::clamp(v[i] + a * dt, -info.max_velocity[i], info.max_velocity[i]);
      q[i] += v[i] * dt;
      if (q[i] < info.min_position[i] || q[i] > info.max_position[i]) {
        const bool upper = q[i] > info.max_position[i];
        q[i] = upper ? info.max_position[i] : info.min_position[i];
        v[i] = 0.0;
        if (activity != ArmActivity::kFaulted) {
          std::ostringstream m;
          m << "joint '" << info.joint_names[i] << "' reached its " << (upper ? "upper" : "lower")
            << " limit " << q[i] << " while moving";
          enterFault(FaultCode::kJointLimit, m.str());
        }
      }
      at_rest = at_rest && std::abs(v[i]) < p.rest_velocity;
    }
    if (activity == ArmActivity::kStopping || activity == ArmActivity::kFaulted) {
      if (at_rest) {
        std::fill(v.begin(), v.end(), 0.0);
        if (activity == ArmActivity::kStopping) activity = ArmActivity::kIdle;
      }
    } else if (activity == ArmActivity::kTrajectory && t >= knots.back().t && at_rest) {
      bool arrived = true;
      for (std::size_t i = 0; i < n; ++i) {
        arrived = arrived && std::abs(q[i] - knots.back().q[i]) < p.arrive_tolerance;
      }
      if (arrived) {
        std::fill(v.begin(), v.end(), 0.0);
        activity = ArmActivity::kIdle;
      }
    }
  }

  void advance(Timestamp now) {
    while (last < now) {
      const Timestamp next = std::min(now, last + p.max_substep);
      const double dt = toSeconds(next - last);
      last = next;
      substep(next, dt);
    }
  }

  bool withinLimits(const std::vector<double>& pos) const {
    for (std::size_t i = 0; i < n; ++i) {
      if (pos[i] < p.info.min_position[i] || pos[i] > p.info.max_position[i]) return false;
    }
    return true;
  }
};

ArmInfo SimArmParams::defaultInfo() {
  ArmInfo info;
  info.name = "sim_arm";
  for (int i = 1; i <= 6; ++i) info.joint_names.push_back("joint_" + std::to_string(i));
  info.min_position.assign(6, -2.9);
  info.max_position.assign(6, 2.9);
  info.max_velocity.assign(6, 1.0);
  info.max_acceleration.assign(6, 4.0);
  return info;
}

SimArm::SimArm(const Clock& clock, SimArmParams params)
    : clock_(clock), s_(std::make_unique<State>()) {
  const ArmInfo& info = params.info;
  const std::size_t n = info.joint_names.size();
  require(n > 0, "ArmInfo has no joints");
  require(info.min_position.size() == n && info.max_position.size() == n &&
              info.max_velocity.size() == n && info.max_acceleration.size() == n,
          "ArmInfo limit vectors must have " + std::to_string(n) + " entries (one per joint)");
  for (std::size_t i = 0; i < n; ++i) {
    const std::string& j = info.joint_names[i];
    require(info.min_position[i] < info.max_position[i],
            "joint '" + j + "': min_position " + std::to_string(info.min_position[i]) +
                " must be < max_position " + std::to_string(info.max_position[i]));
    require(info.max_velocity[i] > 0.0, "joint '" + j + "': max_velocity must be > 0, got " +
                                            std::to_string(info.max_velocity[i]));
    require(info.max_acceleration[i] > 0.0, "joint '" + j +
                                                "': max_acceleration must be > 0, got " +
                                                std::to_string(info.max_acceleration[i]));
  }
  require(info.velocity_command_timeout > Duration{0},
          "velocity_command_timeout must be > 0, got " +
              std::to_string(info.velocity_command_timeout.count()) + " ns");
  require(params.time_constant > Duration{0},
          "time_constant must be > 0, got " + std::to_string(params.time_constant.count()) + " ns");
  require(params.max_substep > Duration{0}, "max_substep must be > 0");
  if (params.initial_position.empty()) {
    params.initial_position.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      params.initial_position[i] = std::clamp(0.0, info.min_position[i], info.max_position[i]);
    }
  }
  require(params.initial_position.size() == n,
          "initial_position has " + std::to_string(params.initial_position.size()) +
              " values, the arm has " + std::to_string(n) + " joints");
  for (std::size_t i = 0; i < n; ++i) {
    const double q = params.initial_position[i];
    require(q >= info.min_position[i] && q <= info.max_position[i],
            "initial position " + std::to_string(q) + " of joint '" + info.joint_names[i] +
                "' is outside [" + std::to_string(info.min_position[i]) + ", " +
                std::to_string(info.max_position[i]) + "]");
  }
  State& s = *s_;
  s.n = n;
  s.tau = toSeconds(params.time_constant);
  s.q = params.initial_position;
  s.v.assign(n, 0.0);
  s.v_des.assign(n, 0.0);
  s.q_ref = s.q;
  s.v_ref.assign(n, 0.0);
  s.a_ref.assign(n, 0.0);
  s.v_cmd.assign(n, 0.0);
  s.last = clock.now();
  s.p = std::move(params);
}

SimArm::~SimArm() = default;

void SimArm::step(Timestamp now) {
  std::lock_guard lock(mutex_);
  s_->advance(now);
}

void SimArm::positions(std::vector<double>& out) {
  std::lock_guard lock(mutex_);
  s_->advance(clock_.now());
  out.assign(s_->q.begin(), s_->q.end());
}

void SimArm::injectFault(FaultCode code, const std::string& message) {
  if (code == FaultCode::kNone) return;
  std::lock_guard lock(mutex_);
  s_->advance(clock_.now());
  s_->enterFault(code, message);
}

void SimArm::setEmergencyStop(bool engaged) {
  std::lock_guard lock(mutex_);
  s_->advance(clock_.now());
  s_->estop = engaged;
  if (engaged) s_->enterFault(FaultCode::kEmergencyStop, "emergency stop engaged");
}

ArmInfo SimArm::info() const { return s_->p.info; }

void SimArm::readState(JointState& out) {
  std::lock_guard lock(mutex_);
  s_->advance(clock_.now());
  out.stamp = s_->last;
  if (out.names.size() != s_->n) out.names = s_->p.info.joint_names;
  out.position.assign(s_->q.begin(), s_->q.end());
  out.velocity.assign(s_->v.begin(), s_->v.end());
  out.effort.assign(s_->n, 0.0);
}

CommandStatus SimArm::commandPositions(const JointPositionCommand& command) {
  std::lock_guard lock(mutex_);
  State& s = *s_;
  s.advance(clock_.now());
  if (s.activity == ArmActivity::kFaulted) return CommandStatus::kRejectedFault;
  if (command.position.size() != s.n || !allFinite(command.position) ||
      command.move_time <= Duration{0}) {
    return CommandStatus::kRejectedInvalid;
  }
  if (!s.withinLimits(command.position)) return CommandStatus::kRejectedLimits;
  const double T = toSeconds(command.move_time);
  // A smooth cubic from rest to rest (finite acceleration, so the arm can follow it). The
  // contract limits the average speed; a cubic peaks at 1.5 times it, where max_velocity
  // clips it and the arm arrives a little late.
  for (std::size_t i = 0; i < s.n; ++i) {
    const double speed = std::abs(command.position[i] - s.q[i]) / T;
    if (speed > s.p.info.max_velocity[i] * (1.0 + 1e-9)) return CommandStatus::kRejectedLimits;
  }
  Knot a{toSeconds(s.last), s.q, std::vector<double>(s.n, 0.0)};
  Knot b{a.t + T, command.position, std::vector<double>(s.n, 0.0)};
  s.knots = {std::move(a), std::move(b)};
  s.activity = ArmActivity::kTrajectory;
  return CommandStatus::kAccepted;
}

CommandStatus SimArm::commandVelocities(const JointVelocityCommand& command) {
  std::lock_guard lock(mutex_);
  State& s = *s_;
  const Timestamp now = clock_.now();
  s.advance(now);
  if (s.activity == ArmActivity::kFaulted) return CommandStatus::kRejectedFault;
  if (command.velocity.size() != s.n || !allFinite(command.velocity) ||
      command.valid_for < Duration{0}) {
    return CommandStatus::kRejectedInvalid;
  }
  for (std::size_t i = 0; i < s.n; ++i) {
    if (std::abs(command.velocity[i]) > s.p.info.max_velocity[i]) {
      return CommandStatus::kRejectedLimits;
    }
  }
  Timestamp expiry = now + s.p.info.velocity_command_timeout;
  if (command.valid_for > Duration{0}) expiry = std::min(expiry, command.stamp + command.valid_for);
  if (expiry <= now) return CommandStatus::kRejectedExpired;
  s.v_cmd = command.velocity;
  s.expiry = expiry;
  s.activity = ArmActivity::kVelocity;
  return CommandStatus::kAccepted;
}

CommandStatus SimArm::commandTrajectory(const JointTrajectory& trajectory) {
  std::lock_guard lock(mutex_);
  State& s = *s_;
  s.advance(clock_.now());
  if (s.activity == ArmActivity::kFaulted) return CommandStatus::kRejectedFault;
  const auto& pts = trajectory.points;
  if (pts.empty()) return CommandStatus::kRejectedInvalid;
  Duration prev{-1};
  for (const JointWaypoint& w : pts) {
    if (w.time_from_start <= prev || w.time_from_start < Duration{0}) {
      return CommandStatus::kRejectedInvalid;
    }
    prev = w.time_from_start;
    if (w.position.size() != s.n || !allFinite(w.position)) return CommandStatus::kRejectedInvalid;
    if (!w.velocity.empty() && (w.velocity.size() != s.n || !allFinite(w.velocity))) {
      return CommandStatus::kRejectedInvalid;
    }
  }
  const double t0 = toSeconds(std::max(trajectory.start, s.last));
  std::vector<Knot> knots;
  knots.reserve(pts.size() + 1);
  if (pts.front().time_from_start > Duration{0}) {
    knots.push_back({t0, s.q, std::vector<double>(s.n, 0.0)});
  } else {
    for (std::size_t i = 0; i < s.n; ++i) {
      if (std::abs(pts.front().position[i] - s.q[i]) > s.p.start_tolerance) {
        return CommandStatus::kRejectedLimits;
      }
    }
  }
  for (const JointWaypoint& w : pts) {
    if (!s.withinLimits(w.position)) return CommandStatus::kRejectedLimits;
    for (std::size_t i = 0; i < w.velocity.size(); ++i) {
      if (std::abs(w.velocity[i]) > s.p.info.max_velocity[i]) {
        return CommandStatus::kRejectedLimits;
      }
    }
    knots.push_back({t0 + toSeconds(w.time_from_start), w.position, w.velocity});
  }
  if (pts.front().time_from_start == Duration{0}) knots.front().q = s.q;
  for (std::size_t k = 1; k < knots.size(); ++k) {
    const double h = knots[k].t - knots[k - 1].t;
    for (std::size_t i = 0; i < s.n; ++i) {
      const double speed = std::abs(knots[k].q[i] - knots[k - 1].q[i]) / h;
      if (speed > s.p.info.max_velocity[i] * (1.0 + 1e-9)) return CommandStatus::kRejectedLimits;
    }
  }
  // Waypoints without velocities: zero at both ends, the mean of the adjacent secants inside.
  for (std::size_t k = 0; k < knots.size(); ++k) {
    if (!knots[k].v.empty()) continue;
    knots[k].v.assign(s.n, 0.0);
    if (k == 0 || k + 1 == knots.size()) continue;
    for (std::size_t i = 0; i < s.n; ++i) {
      const double before = (knots[k].q[i] - knots[k - 1].q[i]) / (knots[k].t - knots[k - 1].t);
      const double after = (knots[k + 1].q[i] - knots[k].q[i]) / (knots[k + 1].t - knots[k].t);
      knots[k].v[i] = (before * after > 0.0) ? 0.5 * (before + after) : 0.0;
    }
  }
  s.knots = std::move(knots);
  s.activity = ArmActivity::kTrajectory;
  return CommandStatus::kAccepted;
}

void SimArm::stop() {
  std::lock_guard lock(mutex_);
  s_->advance(clock_.now());
  if (s_->activity != ArmActivity::kFaulted && s_->activity != ArmActivity::kIdle) {
    s_->activity = ArmActivity::kStopping;
  }
}

ArmActivity SimArm::activity() {
  std::lock_guard lock(mutex_);
  s_->advance(clock_.now());
  return s_->activity;
}

Fault SimArm::fault() {
  std::lock_guard lock(mutex_);
  s_->advance(clock_.now());
  return s_->fault;
}

CommandStatus SimArm::clearFault() {
  std::lock_guard lock(mutex_);
  State& s = *s_;
  s.advance(clock_.now());
  if (s.estop) return CommandStatus::kRejectedFault;
  if (s.activity == ArmActivity::kFaulted) {
    const bool moving = std::any_of(s.v.begin(), s.v.end(), [](double x) { return x != 0.0; });
    s.activity = moving ? ArmActivity::kStopping : ArmActivity::kIdle;
  }
  s.fault = {};
  return CommandStatus::kAccepted;
}

}  // namespace laserbt::drivers::sim::world
