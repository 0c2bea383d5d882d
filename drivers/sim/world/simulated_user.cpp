#include "drivers/sim/world/simulated_user.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <sstream>
#include <stdexcept>

namespace laserbt::drivers::sim::world {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kTremorWeight[3] = {0.5, 0.3, 0.2};
constexpr double kTremorBand[3][2] = {{0.3, 1.0}, {1.0, 3.0}, {6.0, 10.0}};

Eigen::Vector3d direction(const Eigen::Vector2d& g) {
  return {std::cos(g.y()) * std::cos(g.x()), std::cos(g.y()) * std::sin(g.x()), std::sin(g.y())};
}

double wrap(double a) { return std::remainder(a, 2.0 * kPi); }

double minimumJerk(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x * x * x * (10.0 + x * (-15.0 + 6.0 * x));
}

}  // namespace

UserTarget UserTarget::toward(const Eigen::Vector3d& point_base) {
  return {Kind::kPoint, point_base, {}};
}
UserTarget UserTarget::onButton(const std::string& name) { return {Kind::kButton, {}, name}; }
UserTarget UserTarget::lookAway() { return {Kind::kLookAway, {}, {}}; }
UserTarget UserTarget::offTable() { return {Kind::kOffTable, {}, {}}; }

SimulatedUser::SimulatedUser(const UserParams& params,
                             std::map<std::string, Eigen::Vector3d> buttons,
                             const Eigen::Vector3d& initial_target, std::uint64_t seed)
    : p_(params), buttons_(std::move(buttons)) {
  auto bad = [](const std::string& what, double value) {
    std::ostringstream m;
    m << "SimulatedUser: " << what << ", got " << value;
    throw std::invalid_argument(m.str());
  };
  if (!(p_.min_turn_s > 0.0)) bad("min_turn_s must be > 0", p_.min_turn_s);
  if (!(p_.max_turn_s >= p_.min_turn_s)) bad("max_turn_s must be >= min_turn_s", p_.max_turn_s);
  if (!(p_.turn_s_per_rad >= 0.0)) bad("turn_s_per_rad must be >= 0", p_.turn_s_per_rad);
  if (!(p_.tremor_amplitude >= 0.0)) bad("tremor_amplitude must be >= 0", p_.tremor_amplitude);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int axis = 0; axis < 2; ++axis) {
    for (int k = 0; k < 3; ++k) {
      freq_[axis][k] = kTremorBand[k][0] + (kTremorBand[k][1] - kTremorBand[k][0]) * unit(rng);
      phase_[axis][k] = 2.0 * kPi * unit(rng);
    }
  }
  if ((initial_target - p_.head).norm() < 1e-9) bad("initial target is at the head", 0.0);
  from_ = to_ = gazeToward(initial_target);
}

Eigen::Vector2d SimulatedUser::gazeToward(const Eigen::Vector3d& point) const {
  const Eigen::Vector3d d = point - p_.head;
  return {std::atan2(d.y(), d.x()), std::atan2(d.z(), d.head<2>().norm())};
}

Duration SimulatedUser::turnDuration(double angle) const {
  return fromSeconds(
      std::clamp(p_.min_turn_s + p_.turn_s_per_rad * angle, p_.min_turn_s, p_.max_turn_s));
}

void SimulatedUser::turnTo(const UserTarget& target, Timestamp now) {
  Eigen::Vector2d goal = gaze(now);
  switch (target.kind) {
    case UserTarget::Kind::kPoint:
      if ((target.point - p_.head).norm() < 1e-9) {
        throw std::invalid_argument("SimulatedUser: target point is at the head");
      }
      goal = gazeToward(target.point);
      break;
    case UserTarget::Kind::kButton: {
      const auto it = buttons_.find(target.button);
      if (it == buttons_.end()) {
        throw std::invalid_argument("SimulatedUser: unknown keyboard button '" + target.button +
                                    "'");
      }
      goal = gazeToward(it->second);
      break;
    }
    case UserTarget::Kind::kLookAway:
      goal = {kPi, p_.look_away_pitch};
      break;
    case UserTarget::Kind::kOffTable:
      goal = gazeToward(p_.off_table_point);
      break;
  }
  const Eigen::Vector2d start = gaze(now);
  // Turn the short way round in yaw.
  goal.x() = start.x() + wrap(goal.x() - start.x());
  const double angle = std::acos(std::clamp(direction(start).dot(direction(goal)), -1.0, 1.0));
  from_ = start;
  to_ = goal;
  turn_start_ = now;
  turn_end_ = now + turnDuration(angle);
}

void SimulatedUser::setScript(std::vector<UserScriptStep> script) {
  for (const UserScriptStep& step : script) {
    if (step.target.kind == UserTarget::Kind::kButton && buttons_.count(step.target.button) == 0) {
      throw std::invalid_argument("SimulatedUser: script names unknown keyboard button '" +
                                  step.target.button + "'");
    }
  }
  std::stable_sort(script.begin(), script.end(),
                   [](const UserScriptStep& a, const UserScriptStep& b) { return a.at < b.at; });
  script_ = std::move(script);
  next_step_ = 0;
}

void SimulatedUser::step(Timestamp now) {
  while (next_step_ < script_.size() && script_[next_step_].at <= now) {
    const UserScriptStep& s = script_[next_step_++];
    turnTo(s.target, std::max(s.at, turn_start_));
  }
}

Eigen::Vector2d SimulatedUser::gaze(Timestamp t) const {
  if (t >= turn_end_) return to_;
  if (t <= turn_start_) return from_;
  const double x = toSeconds(t - turn_start_) / toSeconds(turn_end_ - turn_start_);
  return from_ + (to_ - from_) * minimumJerk(x);
}

Eigen::Vector2d SimulatedUser::tremor(Timestamp t) const {
  const double s = toSeconds(t);
  Eigen::Vector2d out(0.0, 0.0);
  for (int axis = 0; axis < 2; ++axis) {
    for (int k = 0; k < 3; ++k) {
      out[axis] += kTremorWeight[k] * p_.tremor_amplitude *
                   std::sin(2.0 * kPi * freq_[axis][k] * s + phase_[axis][k]);
    }
  }
  return out;
}

Eigen::Vector3d SimulatedUser::laserDirection(Timestamp t) const {
  return direction(gaze(t) + tremor(t));
}

}  // namespace laserbt::drivers::sim::world
