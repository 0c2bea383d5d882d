// The arm motion nodes of the laser interface: PlanAndGo, GoToPose (plan + timed trajectory),
// TwistJog and Yaw (Cartesian jogs through RobotContext::commandTwist), Grip, StopArm and the
// TargetReachable condition. Contract: the node catalogue (ports, defaults, semantics).
//
// Planning runs synchronously in onStart: the planner gets no clock, so its collision-check
// budget bounds it and, with OMPL seeded once, the same tree gives the same motion every run.

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "bt_nodes/laser/laser_nodes.h"
#include "bt_nodes/laser/node_support.h"
#include "bt_nodes/laser/trajectory_execution.h"
#include "motion/ik_solver.h"
#include "motion/planner.h"

namespace laserbt::laser {
namespace {

using bt::InputPort;
using bt::NodeStatus;
using bt::OutputPort;
using bt::PortsList;

/// OMPL's process-wide seed; any fixed value makes plans repeatable.
constexpr std::uint32_t kPlanningSeed = 7411;

void seedPlanningOnce() {
  static std::once_flag once;
  std::call_once(once, [] { motion::seedPlanningRandomness(kPlanningSeed); });
}

std::string formatPoint(const Eigen::Vector3d& p) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "(%.3f, %.3f, %.3f) m", p.x(), p.y(), p.z());
  return buf;
}

std::string number(double v) { return bt::Convert<double>::toString(v); }

motion::JointVector jointsOf(const drivers::JointState& s) {
  motion::JointVector q = motion::JointVector::Zero();
  for (int i = 0; i < motion::kArmDof && i < static_cast<int>(s.position.size()); ++i) {
    q[i] = s.position[i];
  }
  return q;
}

motion::JointVector currentJoints(RobotContext& ctx) { return jointsOf(ctx.arm().state()); }

// ---- load-time rules ----
std::string orientationRule(const std::any& v) { return oneOf(v, {"top", "current"}); }
std::string frameRule(const std::any& v) { return oneOf(v, {"base", "tool"}); }
std::string actionRule(const std::any& v) { return oneOf(v, {"open", "close"}); }
std::string nonZeroFinite(const std::any& value) {
  const double* v = std::any_cast<double>(&value);
  if (v && !(std::isfinite(*v) && *v != 0.0)) return "must be finite and not 0, not " + number(*v);
  return {};
}
std::string finiteDouble(const std::any& value) {
  const double* v = std::any_cast<double>(&value);
  if (v && !std::isfinite(*v)) return "must be finite, not " + number(*v);
  return {};
}

/// Reads the target ports shared by PlanAndGo and TargetReachable: the tool position
/// target + offset [m, base_link] and the orientation rule.
struct TargetSpec {
  Eigen::Vector3d p_BaseTool;
  bool keep_orientation = false;  ///< "current": keep the tool's orientation, else top grasp
};

/// The ports readTarget reads.
PortsList targetPorts() {
  return {
      bt::checked(InputPort<bt::Vector3>("target", "point to move the tool to [m, base_link]"),
                  finiteVector3),
      bt::checked(InputPort<std::string>("orientation", std::string("top"),
                                         "top: tool z pointing down, yaw free (top grasp); "
                                         "current: keep the tool's current orientation"),
                  orientationRule),
      bt::checked(InputPort<bt::Vector3>("offset", bt::Vector3{},
                                         "added to target [m, base_link], e.g. 0;0;0.1 to "
                                         "stop 10 cm above it"),
                  finiteVector3),
  };
}

TargetSpec readTarget(const bt::TreeNode& node) {
  TargetSpec t;
  const Eigen::Vector3d target = toEigen(requireInput<bt::Vector3>(node, "target"));
  const Eigen::Vector3d offset = toEigen(requireInput<bt::Vector3>(node, "offset"));
  if (!target.allFinite() || !offset.allFinite()) {
    throw bt::NodeError(node.path(), "target and offset must be finite, not " +
                                         formatPoint(target) + " + " + formatPoint(offset));
  }
  t.p_BaseTool = target + offset;
  const std::string orientation = requireInput<std::string>(node, "orientation");
  requireOneOf(node, "orientation", orientation, {"top", "current"});
  t.keep_orientation = orientation == "current";
  return t;
}

double readSpeedScale(const bt::TreeNode& node) {
  const double s = requireInput<double>(node, "speed_scale");
  if (!(s > 0.0 && s <= 1.0)) {
    throw bt::NodeError(node.path(), "port 'speed_scale' must be in (0, 1], not " + number(s));
  }
  return s;
}

/// A planned motion being executed: shared by PlanAndGo and GoToPose.
class PlannedMotion {
 public:
  /// Plans with the context's planner parameters, speeds scaled by `speed_scale` times the
  /// context's speed scale, and starts the trajectory. Returns the failure text (reported to
  /// the context as `kind`) or "" when the arm moves.
  std::string start(RobotContext& ctx, const bt::TreeNode& node, double speed_scale,
                    const std::function<motion::PlanResult(const motion::Planner&,
                                                           const motion::JointVector&)>& plan,
                    const std::string& what) {
    seedPlanningOnce();
    // A jog still in force would fight the trajectory in the control loop.
    ctx.clearCommand();
    const motion::JointVector q0 = currentJoints(ctx);
    const std::unique_ptr<motion::CollisionWorld> world = ctx.makeCollisionWorld();
    motion::PlannerParams params = ctx.motionConfig().planner;
    const double scale = speed_scale * ctx.speedScale();
    // Velocities scale by `scale` and accelerations by its square: the nominal motion slowed
    // down in time, so a slower motion is longer by 1/scale whatever its profile.
    // The small margin keeps the timed samples inside the driver's exact limit checks (the
    // waypoint times are rounded to nanoseconds, so a segment at full speed would come out a
    // hair above the joint's limit and be refused).
    params.velocity_scale *= scale * kLimitMargin;
    params.acceleration_scale *= scale * scale * kLimitMargin;
    const motion::Planner planner(ctx.robotModel(), *world, params);  // no clock: deterministic
    const motion::PlanResult result = plan(planner, q0);
    if (result.status != motion::PlanStatus::kSuccess) {
      const std::string reason = std::string(motion::toString(result.status)) + ": " +
                                 (result.reason.empty() ? "no detail" : result.reason);
      ctx.reportFailure("planning", node.path(), "no motion to " + what + ": " + reason);
      return reason;
    }
    goal_ = result.trajectory.waypoints().back();
    duration_ = result.trajectory.duration();
    at_goal_ = duration_ <= 0.0;  // already there: nothing to send (the driver wants motion)
    if (at_goal_) return {};
    execution_.emplace(ctx.arm(), ctx.clock());
    const drivers::CommandStatus status = execution_->start(result.trajectory);
    if (status != drivers::CommandStatus::kAccepted) {
      execution_.reset();
      const drivers::Fault fault = ctx.arm().fault();
      std::string reason = "the arm refused the trajectory (" + std::string(toString(status)) + ")";
      if (fault.active()) reason += ": " + fault.message;
      ctx.reportFailure("arm", node.path(), "motion to " + what + ": " + reason);
      return reason;
    }
    return {};
  }

  /// RUNNING while moving; SUCCESS once the arm rests at the goal; FAILURE (reported, `error`
  /// set) on an arm fault or when the arm ends the motion elsewhere.
  NodeStatus poll(RobotContext& ctx, const bt::TreeNode& node, std::string& error) {
    drivers::Arm& arm = ctx.arm();
    const drivers::Fault fault = arm.fault();
    if (fault.active()) {
      execution_.reset();
      error = "arm fault (" + std::string(toString(fault.code)) + "): " + fault.message;
      ctx.reportFailure("arm", node.path(), error);
      return NodeStatus::Failure;
    }
    const drivers::ArmActivity activity = arm.activity();
    if (execution_->running() || activity == drivers::ArmActivity::kTrajectory) {
      // The simulated and real arms lag behind the reference a little; a motion that does not
      // settle long after its planned end is stuck.
      if (execution_->elapsed() > duration_ + kSettleTimeout) {
        error = "the arm did not reach the goal within " + number(kSettleTimeout) +
                " s of the planned end (" + number(duration_) + " s)";
        execution_->stop();
        execution_.reset();
        ctx.reportFailure("arm", node.path(), error);
        return NodeStatus::Failure;
      }
      return NodeStatus::Running;
    }
    if (activity == drivers::ArmActivity::kStopping) return NodeStatus::Running;
    execution_.reset();
    arm.readState(state_);
    const double miss = (jointsOf(state_) - goal_).cwiseAbs().maxCoeff();
    if (miss > kGoalTolerance) {
      error = "the motion ended " + number(miss) + " rad from its goal (arm " +
              std::string(toString(activity)) + ")";
      ctx.reportFailure("arm", node.path(), error);
      return NodeStatus::Failure;
    }
    return NodeStatus::Success;
  }

  /// True when start() found the arm already at the goal (nothing moves: SUCCESS at once).
  bool atGoal() const { return at_goal_; }

  /// Path-preserving stop of a motion in progress.
  void halt() {
    if (execution_) execution_->stop();
    execution_.reset();
  }

 private:
  static constexpr double kLimitMargin = 0.999;   // fraction of the planned speed limits
  static constexpr double kSettleTimeout = 5.0;   // [s]
  static constexpr double kGoalTolerance = 0.01;  // [rad] per joint

  std::optional<TrajectoryExecution> execution_;
  motion::JointVector goal_ = motion::JointVector::Zero();
  double duration_ = 0.0;
  bool at_goal_ = false;
  drivers::JointState state_;
};

// ---------------------------------------------------------------------------------------------

class PlanAndGo final : public bt::StatefulActionNode {
 public:
  PlanAndGo(bt::NodeConfig config, RobotContext* context)
      : StatefulActionNode(std::move(config)), context_(context) {}

  static PortsList providedPorts() {
    PortsList ports = targetPorts();
    ports.push_back(bt::checked(InputPort<double>("speed_scale", 1.0,
                                                  "fraction of the nominal joint speeds, (0, 1], "
                                                  "times the context's speed scale"),
                                openUnitFraction));
    ports.push_back(OutputPort<std::string>("error", "why the motion failed; empty on success"));
    return ports;
  }

 protected:
  NodeStatus onStart() override {
    RobotContext& ctx = requireContext(context_, *this);
    const TargetSpec t = readTarget(*this);
    const double scale = readSpeedScale(*this);
    writeOutput(*this, "error", std::string());
    motion::PlanTarget target = motion::PlanTarget::topGrasp(t.p_BaseTool);
    if (t.keep_orientation) {
      Eigen::Isometry3d X = ctx.robotModel().toolPose(currentJoints(ctx));
      X.translation() = t.p_BaseTool;
      target = motion::PlanTarget::pose(X);
    }
    const std::string error = motion_.start(
        ctx, *this, scale,
        [&target](const motion::Planner& p, const motion::JointVector& q0) {
          return p.plan(q0, target);
        },
        formatPoint(t.p_BaseTool));
    if (!error.empty()) {
      writeOutput(*this, "error", error);
      return NodeStatus::Failure;
    }
    if (motion_.atGoal()) return NodeStatus::Success;
    target_ = t.p_BaseTool;
    ctx.announceTarget(target_);
    return NodeStatus::Running;
  }

  NodeStatus onRunning() override {
    RobotContext& ctx = requireContext(context_, *this);
    std::string error;
    const NodeStatus s = motion_.poll(ctx, *this, error);
    if (s == NodeStatus::Running) return s;
    ctx.announceTarget(std::nullopt);
    writeOutput(*this, "error", error);
    return s;
  }

  void onHalted() override {
    motion_.halt();
    if (context_) context_->announceTarget(std::nullopt);
  }

 private:
  RobotContext* context_;
  PlannedMotion motion_;
  Eigen::Vector3d target_ = Eigen::Vector3d::Zero();
};

// ---------------------------------------------------------------------------------------------

class GoToPose final : public bt::StatefulActionNode {
 public:
  GoToPose(bt::NodeConfig config, RobotContext* context)
      : StatefulActionNode(std::move(config)), context_(context) {}

  static PortsList providedPorts() {
    return {
        InputPort<std::string>("pose", std::string("home"),
                               "a named joint configuration of the robot config (home, ...)"),
        bt::checked(InputPort<double>("speed_scale", 1.0,
                                      "fraction of the nominal joint speeds, (0, 1], times the "
                                      "context's speed scale"),
                    openUnitFraction),
    };
  }

 protected:
  NodeStatus onStart() override {
    RobotContext& ctx = requireContext(context_, *this);
    const std::string name = requireInput<std::string>(*this, "pose");
    const double scale = readSpeedScale(*this);
    const std::optional<motion::JointVector> goal = ctx.namedPose(name);
    if (!goal) {
      std::string known;
      for (const std::string& n : ctx.namedPoseNames()) known += (known.empty() ? "" : ", ") + n;
      throw bt::NodeError(path(), "unknown pose '" + name +
                                      "'; known poses: " + (known.empty() ? "(none)" : known));
    }
    const std::string error = motion_.start(
        ctx, *this, scale,
        [&goal](const motion::Planner& p, const motion::JointVector& q0) {
          return p.planToJoints(q0, *goal);
        },
        "pose '" + name + "'");
    if (!error.empty()) return NodeStatus::Failure;
    if (motion_.atGoal()) return NodeStatus::Success;
    ctx.announceTarget(ctx.robotModel().toolPose(*goal).translation());
    return NodeStatus::Running;
  }

  NodeStatus onRunning() override {
    RobotContext& ctx = requireContext(context_, *this);
    std::string error;
    const NodeStatus s = motion_.poll(ctx, *this, error);
    if (s != NodeStatus::Running) ctx.announceTarget(std::nullopt);
    return s;
  }

  void onHalted() override {
    motion_.halt();
    if (context_) context_->announceTarget(std::nullopt);
  }

 private:
  RobotContext* context_;
  PlannedMotion motion_;
};

// ---------------------------------------------------------------------------------------------

class TwistJog final : public bt::StatefulActionNode {
 public:
  TwistJog(bt::NodeConfig config, RobotContext* context)
      : StatefulActionNode(std::move(config)), context_(context) {}

  static PortsList providedPorts() {
    return {
        bt::checked(InputPort<bt::Vector3>("linear", bt::Vector3{},
                                           "tool origin velocity [m/s] in `frame` (the paper "
                                           "jogs at 0.025 m/s)"),
                    finiteVector3),
        bt::checked(InputPort<bt::Vector3>("angular", bt::Vector3{},
                                           "angular velocity [rad/s] about the tool origin, "
                                           "about the axes of `frame` (the paper: 0.25 rad/s)"),
                    finiteVector3),
        bt::checked(InputPort<std::string>("frame", std::string("base"),
                                           "base: base_link axes; tool: the tool frame's axes"),
                    frameRule),
        bt::checked(
            InputPort<double>("duration", 0.0, "[s] SUCCESS after this long; 0: jog until halted"),
            nonNegativeDouble),
    };
  }

 protected:
  NodeStatus onStart() override {
    RobotContext& ctx = requireContext(context_, *this);
    const Eigen::Vector3d linear = toEigen(requireInput<bt::Vector3>(*this, "linear"));
    const Eigen::Vector3d angular = toEigen(requireInput<bt::Vector3>(*this, "angular"));
    if (!linear.allFinite() || !angular.allFinite()) {
      throw bt::NodeError(path(), "linear and angular must be finite");
    }
    const std::string frame = requireInput<std::string>(*this, "frame");
    requireOneOf(*this, "frame", frame, {"base", "tool"});
    duration_ = requireNonNegative(*this, "duration");
    const motion::TwistFrame f =
        frame == "tool" ? motion::TwistFrame::kTool : motion::TwistFrame::kBase;
    twist_ = motion::TwistCommand{};
    twist_.linear = linear;
    twist_.angular = angular;
    twist_.linear_frame = f;
    twist_.angular_frame = f;
    started_ = ctx.clock().now();
    return step(ctx);
  }

  NodeStatus onRunning() override { return step(requireContext(context_, *this)); }

  void onHalted() override {
    if (context_) context_->clearCommand();
  }

 private:
  NodeStatus step(RobotContext& ctx) {
    const drivers::Fault fault = ctx.arm().fault();
    if (fault.active()) {
      ctx.clearCommand();
      ctx.reportFailure(
          "arm", path(),
          "jog stopped: arm fault (" + std::string(toString(fault.code)) + "): " + fault.message);
      return NodeStatus::Failure;
    }
    const Timestamp now = ctx.clock().now();
    if (duration_ > 0.0 && now - started_ >= fromSeconds(duration_)) {
      ctx.clearCommand();
      return NodeStatus::Success;
    }
    twist_.stamp = now;
    ctx.commandTwist(twist_);
    return NodeStatus::Running;
  }

  RobotContext* context_;
  motion::TwistCommand twist_;
  double duration_ = 0.0;
  Timestamp started_{0};
};

// ---------------------------------------------------------------------------------------------

class Yaw final : public bt::StatefulActionNode {
 public:
  Yaw(bt::NodeConfig config, RobotContext* context)
      : StatefulActionNode(std::move(config)), context_(context) {}

  static PortsList providedPorts() {
    return {
        bt::checked(InputPort<double>("rate", 0.25,
                                      "[rad/s] about the tool z axis (the gripper's pointing "
                                      "axis); the sign gives the direction"),
                    nonZeroFinite),
        bt::checked(InputPort<double>("angle", 0.0,
                                      "[rad] SUCCESS after rotating |angle| (measured on the "
                                      "tool pose); 0: rotate until halted. n turns: n*6.283"),
                    finiteDouble),
    };
  }

 protected:
  NodeStatus onStart() override {
    RobotContext& ctx = requireContext(context_, *this);
    rate_ = requireInput<double>(*this, "rate");
    if (!(std::isfinite(rate_) && rate_ != 0.0)) {
      throw bt::NodeError(path(), "port 'rate' must be finite and not 0, not " + number(rate_));
    }
    const double angle = requireInput<double>(*this, "angle");
    if (!std::isfinite(angle)) {
      throw bt::NodeError(path(), "port 'angle' must be finite, not " + number(angle));
    }
    goal_ = std::abs(angle);
    turned_ = 0.0;
    R_last_ = toolRotation(ctx);
    best_ = 0.0;
    last_progress_ = ctx.clock().now();
    return step(ctx);
  }

  NodeStatus onRunning() override { return step(requireContext(context_, *this)); }

  void onHalted() override {
    if (context_) context_->clearCommand();
  }

 private:
  static constexpr double kDoneTolerance = 0.004;  // [rad] remaining angle counted as done
  static constexpr double kApproachGain = 4.0;     // [1/s] speed = gain * remaining near the end
  static constexpr double kMinRate = 0.02;         // [rad/s] slowest approach speed
  static constexpr double kStallTime = 2.0;        // [s] without progress = the arm cannot turn

  Eigen::Matrix3d toolRotation(RobotContext& ctx) {
    ctx.arm().readState(state_);
    return ctx.robotModel().toolPose(jointsOf(state_)).linear();
  }

  NodeStatus step(RobotContext& ctx) {
    const drivers::Fault fault = ctx.arm().fault();
    if (fault.active()) {
      ctx.clearCommand();
      ctx.reportFailure(
          "arm", path(),
          "yaw stopped: arm fault (" + std::string(toString(fault.code)) + "): " + fault.message);
      return NodeStatus::Failure;
    }
    const Timestamp now = ctx.clock().now();
    // Rotation since the last tick about the tool's own z axis (the increment is small, so
    // the z component of its angle-axis is the yaw turned).
    const Eigen::Matrix3d R = toolRotation(ctx);
    const Eigen::AngleAxisd delta(R_last_.transpose() * R);
    turned_ += delta.angle() * delta.axis().z();
    R_last_ = R;
    double speed = std::abs(rate_);
    if (goal_ > 0.0) {
      const double progress = turned_ * (rate_ > 0.0 ? 1.0 : -1.0);
      const double remaining = goal_ - progress;
      if (remaining <= kDoneTolerance) {
        ctx.clearCommand();
        return NodeStatus::Success;
      }
      if (progress > best_ + 1e-3) {
        best_ = progress;
        last_progress_ = now;
      } else if (now - last_progress_ > fromSeconds(kStallTime)) {
        ctx.clearCommand();
        ctx.reportFailure("arm", path(),
                          "yaw stalled after " + number(progress) + " of " + number(goal_) +
                              " rad (joint limit or singularity?)");
        return NodeStatus::Failure;
      }
      speed = std::clamp(kApproachGain * remaining, std::min(kMinRate, speed), speed);
    }
    motion::TwistCommand twist;
    twist.angular = Eigen::Vector3d(0.0, 0.0, rate_ > 0.0 ? speed : -speed);
    twist.linear_frame = motion::TwistFrame::kBase;
    twist.angular_frame = motion::TwistFrame::kTool;
    twist.stamp = now;
    ctx.commandTwist(twist);
    return NodeStatus::Running;
  }

  RobotContext* context_;
  double rate_ = 0.25;
  double goal_ = 0.0;    // [rad], 0: until halted
  double turned_ = 0.0;  // [rad] signed, about tool z
  double best_ = 0.0;
  Timestamp last_progress_{0};
  Eigen::Matrix3d R_last_ = Eigen::Matrix3d::Identity();
  drivers::JointState state_;
};

// ---------------------------------------------------------------------------------------------

class Grip final : public bt::StatefulActionNode {
 public:
  Grip(bt::NodeConfig config, RobotContext* context)
      : StatefulActionNode(std::move(config)), context_(context) {}

  static PortsList providedPorts() {
    return {
        bt::checked(InputPort<std::string>("action", std::string("close"), "open | close"),
                    actionRule),
        bt::checked(InputPort<double>("effort", 0.5,
                                      "closing effort, fraction 0..1 of the gripper's maximum"),
                    unitFraction),
        bt::checked(InputPort<double>("timeout", 3.0,
                                      "[s] FAILURE when the jaws have not finished by then"),
                    positiveDouble),
        OutputPort<bool>("holding", "true when the jaws hold an object at the end"),
    };
  }

 protected:
  NodeStatus onStart() override {
    RobotContext& ctx = requireContext(context_, *this);
    const std::string action = requireInput<std::string>(*this, "action");
    requireOneOf(*this, "action", action, {"open", "close"});
    const double effort = requireInput<double>(*this, "effort");
    if (!(effort >= 0.0 && effort <= 1.0)) {
      throw bt::NodeError(path(), "port 'effort' must be in [0, 1], not " + number(effort));
    }
    timeout_ = requirePositive(*this, "timeout");
    closing_ = action == "close";
    drivers::Gripper* g = ctx.gripper();
    if (!g) return fail(ctx, "no gripper is configured");
    const drivers::CommandStatus s = closing_ ? g->close(effort) : g->open();
    if (s != drivers::CommandStatus::kAccepted) {
      const drivers::Fault fault = g->fault();
      return fail(ctx, "the gripper refused to " + action + " (" + std::string(toString(s)) + ")" +
                           (fault.active() ? ": " + fault.message : ""));
    }
    max_opening_ = g->info().max_opening;
    started_ = ctx.clock().now();
    last_change_ = started_;
    last_position_ = g->state().position;
    return step(ctx);
  }

  NodeStatus onRunning() override { return step(requireContext(context_, *this)); }

  void onHalted() override {}  // the Gripper interface has no stop: the jaws finish their move

 private:
  static constexpr double kDoneFraction = 0.02;  // of max_opening: counts as fully open/closed
  static constexpr double kStallTime = 0.3;      // [s] jaws not moving = stopped on something
  static constexpr double kStallMotion = 1e-4;   // [m] smaller changes count as not moving

  NodeStatus fail(RobotContext& ctx, const std::string& message) {
    ctx.reportFailure("gripper", path(), message);
    if (drivers::Gripper* g = ctx.gripper()) {
      writeOutput(*this, "holding", g->state().holding);
    } else {
      writeOutput(*this, "holding", false);
    }
    return NodeStatus::Failure;
  }

  NodeStatus step(RobotContext& ctx) {
    drivers::Gripper* g = ctx.gripper();
    if (!g) return fail(ctx, "the gripper went away");
    const drivers::Fault fault = g->fault();
    if (fault.active()) {
      return fail(ctx,
                  "gripper fault (" + std::string(toString(fault.code)) + "): " + fault.message);
    }
    const Timestamp now = ctx.clock().now();
    const drivers::GripperState st = g->state();
    if (std::abs(st.position - last_position_) > kStallMotion) {
      last_position_ = st.position;
      last_change_ = now;
    }
    const bool stalled = now - last_change_ >= fromSeconds(kStallTime);
    const bool done = closing_
                          ? (st.holding || st.position <= kDoneFraction * max_opening_ || stalled)
                          : st.position >= (1.0 - kDoneFraction) * max_opening_;
    if (done) {
      writeOutput(*this, "holding", st.holding);
      return NodeStatus::Success;
    }
    if (now - started_ >= fromSeconds(timeout_)) {
      return fail(ctx, std::string("the gripper did not ") + (closing_ ? "close" : "open") +
                           " within " + number(timeout_) + " s (opening " + number(st.position) +
                           " of " + number(max_opening_) + " m)");
    }
    return NodeStatus::Running;
  }

  RobotContext* context_;
  bool closing_ = true;
  double timeout_ = 3.0;
  double max_opening_ = 0.08;
  Timestamp started_{0};
  Timestamp last_change_{0};
  double last_position_ = 0.0;
};

// ---------------------------------------------------------------------------------------------

class StopArm final : public bt::SyncActionNode {
 public:
  StopArm(bt::NodeConfig config, RobotContext* context)
      : SyncActionNode(std::move(config)), context_(context) {}
  static PortsList providedPorts() { return {}; }

 protected:
  NodeStatus onTick() override {
    RobotContext& ctx = requireContext(context_, *this);
    ctx.clearCommand();
    ctx.arm().stop();
    return NodeStatus::Success;
  }

 private:
  RobotContext* context_;
};

// ---------------------------------------------------------------------------------------------

class TargetReachable final : public bt::ConditionNode {
 public:
  TargetReachable(bt::NodeConfig config, RobotContext* context)
      : ConditionNode(std::move(config)), context_(context) {}

  static PortsList providedPorts() { return targetPorts(); }

 protected:
  NodeStatus tick() override {
    RobotContext& ctx = requireContext(context_, *this);
    const TargetSpec t = readTarget(*this);
    const motion::JointVector q0 = currentJoints(ctx);
    const std::unique_ptr<motion::CollisionWorld> world = ctx.makeCollisionWorld();
    if (world->pointInObstacle(t.p_BaseTool)) return NodeStatus::Failure;
    const motion::IkSolver ik(ctx.robotModel());
    const auto free = [&world](const motion::JointVector& q) { return !world->inCollision(q); };
    std::vector<motion::JointVector> solutions;
    motion::IkStatus status;
    if (t.keep_orientation) {
      Eigen::Isometry3d X = ctx.robotModel().toolPose(q0);
      X.translation() = t.p_BaseTool;
      status = ik.solve(X, q0, solutions, free);
    } else {
      status = ik.solveTopGrasp(t.p_BaseTool, q0, solutions, free);
    }
    return status == motion::IkStatus::kSuccess ? NodeStatus::Success : NodeStatus::Failure;
  }

 private:
  RobotContext* context_;
};

/// `name` is every node's label, so it cannot be GoToPose's pose port: a tree written
/// <GoToPose name="rest"/> would silently go to the default pose. Refused at load time.
std::string goToPoseCheck(const bt::StaticNode& node) {
  if (node.literal("name") && !node.literal("pose")) {
    return "the pose is given by the port 'pose' ('name' is the node's label): write pose=\"" +
           *node.literal("name") + "\"";
  }
  return {};
}

}  // namespace

void registerMotionNodes(bt::NodeRegistry& registry, RobotContext* context) {
  registerContextNode<PlanAndGo>(
      registry, "PlanAndGo",
      "Plans a collision-free motion of the tool to target + offset (top grasp or the current "
      "orientation) and executes it. RUNNING while moving, SUCCESS at the end; FAILURE with a "
      "reported reason when the target is unreachable or no path exists, or on an arm fault. "
      "Halting stops the arm on the planned path.",
      context);
  registerContextNode<GoToPose>(
      registry, "GoToPose",
      "Plans and executes a collision-free motion to the named joint configuration `pose` "
      "(home, ...). An unknown name is an error listing the known ones.",
      context, goToPoseCheck);
  registerContextNode<TwistJog>(
      registry, "TwistJog",
      "Jogs the tool with a constant twist, refreshed every tick (the control loop stops the "
      "arm when ticks stop). RUNNING until halted, or SUCCESS after duration. Halting stops.",
      context);
  registerContextNode<Yaw>(
      registry, "Yaw",
      "Rotates the gripper about its own pointing axis (tool z) at rate. angle 0: until halted; "
      "else SUCCESS after turning |angle| (unscrewing n turns: n*6.283). Halting stops.",
      context);
  registerContextNode<Grip>(
      registry, "Grip",
      "Opens or closes the gripper. SUCCESS when open, or closed (on an object or fully); "
      "FAILURE on a gripper fault, after timeout, or without a gripper. Output holding.",
      context);
  registerContextNode<StopArm>(registry, "StopArm",
                               "Drops any jog command and stops the arm. SUCCESS.", context);
  registerContextNode<TargetReachable>(
      registry, "TargetReachable",
      "SUCCESS when inverse kinematics finds a collision-free configuration within the joint "
      "limits that puts the tool at target + offset (top grasp or the current orientation).",
      context);
}

}  // namespace laserbt::laser
