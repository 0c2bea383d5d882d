// Conditions on the gripper (open, closed, holding), feedback to the user, and the speed scale
// of motions and jogs.

#include <string>

#include "bt_nodes/laser/laser_nodes.h"
#include "bt_nodes/laser/node_support.h"

namespace laserbt::laser {
namespace {

enum class GripperQuery { kOpen, kClosed, kHolding };

/// GripperOpen, GripperClosed and GripperHolding: FAILURE without a gripper.
template <GripperQuery query>
class GripperConditionNode final : public bt::ConditionNode {
 public:
  GripperConditionNode(bt::NodeConfig config, RobotContext* context)
      : ConditionNode(std::move(config)), context_(context) {}

  static bt::PortsList providedPorts() {
    if constexpr (query == GripperQuery::kOpen) {
      return {bt::checked(bt::InputPort<double>(
                              "min_opening", 0.9,
                              "SUCCESS when the opening is at least this fraction of the maximum"),
                          unitFraction)};
    } else if constexpr (query == GripperQuery::kClosed) {
      return {bt::checked(
          bt::InputPort<double>("max_opening", 0.1,
                                "SUCCESS when the opening is at most this fraction of the maximum"),
          unitFraction)};
    } else {
      return {};
    }
  }

 protected:
  bt::NodeStatus tick() override {
    RobotContext& context = requireContext(context_, *this);
    drivers::Gripper* gripper = context.gripper();
    if (!gripper) return bt::NodeStatus::Failure;
    const drivers::GripperState state = gripper->state();
    bool ok = false;
    if constexpr (query == GripperQuery::kHolding) {
      ok = state.holding;
    } else {
      const double max_opening = gripper->info().max_opening;
      const double fraction = max_opening > 0.0 ? state.position / max_opening : 0.0;
      if constexpr (query == GripperQuery::kOpen) {
        ok = !state.holding && fraction >= fractionPort("min_opening");
      } else {
        ok = state.holding || fraction <= fractionPort("max_opening");
      }
    }
    return ok ? bt::NodeStatus::Success : bt::NodeStatus::Failure;
  }

 private:
  double fractionPort(std::string_view port) const {
    const double v = requireInput<double>(*this, port);
    if (!(v >= 0.0 && v <= 1.0)) {
      throw bt::NodeError(path(), "port '" + std::string(port) + "' must be in [0, 1], not " +
                                      bt::Convert<double>::toString(v));
    }
    return v;
  }

  RobotContext* context_;
};

std::string beepRule(const std::any& value) {
  return oneOf(value, {"info", "confirm", "warning", "error", "none"});
}

class UserFeedbackNode final : public bt::SyncActionNode {
 public:
  UserFeedbackNode(bt::NodeConfig config, RobotContext* context)
      : SyncActionNode(std::move(config)), context_(context) {}
  static bt::PortsList providedPorts() {
    return {bt::checked(bt::InputPort<std::string>("beep", "confirm",
                                                   "info, confirm, warning, error or none"),
                        beepRule),
            bt::InputPort<std::string>("say", "", "a short phrase to speak; \"\" says nothing")};
  }

 protected:
  bt::NodeStatus onTick() override {
    RobotContext& context = requireContext(context_, *this);
    const auto beep = requireInput<std::string>(*this, "beep");
    const auto say = requireInput<std::string>(*this, "say");
    requireOneOf(*this, "beep", beep, {"info", "confirm", "warning", "error", "none"});
    drivers::Feedback* feedback = context.feedback();
    if (!feedback) return bt::NodeStatus::Success;
    if (beep == "info") feedback->beep(drivers::BeepKind::kInfo);
    if (beep == "confirm") feedback->beep(drivers::BeepKind::kConfirm);
    if (beep == "warning") feedback->beep(drivers::BeepKind::kWarning);
    if (beep == "error") feedback->beep(drivers::BeepKind::kError);
    if (!say.empty()) feedback->say(say);
    return bt::NodeStatus::Success;
  }

 private:
  RobotContext* context_;
};

class SetSpeedScaleNode final : public bt::SyncActionNode {
 public:
  SetSpeedScaleNode(bt::NodeConfig config, RobotContext* context)
      : SyncActionNode(std::move(config)), context_(context) {}
  static bt::PortsList providedPorts() {
    return {bt::checked(
        bt::InputPort<double>("scale", 1.0,
                              "fraction of the nominal speeds for motions and jogs, (0, 1]"),
        openUnitFraction)};
  }

 protected:
  bt::NodeStatus onTick() override {
    RobotContext& context = requireContext(context_, *this);
    const double scale = requireInput<double>(*this, "scale");
    if (!(scale > 0.0 && scale <= 1.0)) {
      throw bt::NodeError(
          path(), "port 'scale' must be in (0, 1], not " + bt::Convert<double>::toString(scale));
    }
    context.setSpeedScale(scale);
    return bt::NodeStatus::Success;
  }

 private:
  RobotContext* context_;
};

}  // namespace

void registerGripperNodes(bt::NodeRegistry& registry, RobotContext* context) {
  registerContextNode<GripperConditionNode<GripperQuery::kOpen>>(
      registry, "GripperOpen",
      "SUCCESS when the gripper is open at least min_opening of its maximum and holds nothing; "
      "FAILURE without a gripper",
      context);
  registerContextNode<GripperConditionNode<GripperQuery::kClosed>>(
      registry, "GripperClosed",
      "SUCCESS when the gripper is closed to at most max_opening of its maximum, or holds "
      "something; FAILURE without a gripper",
      context);
  registerContextNode<GripperConditionNode<GripperQuery::kHolding>>(
      registry, "GripperHolding",
      "SUCCESS when the gripper holds something between its jaws; FAILURE without a gripper",
      context);
  registerContextNode<UserFeedbackNode>(
      registry, "UserFeedback",
      "Beeps (`beep`) and/or speaks (`say`) to the user; SUCCESS, also without a feedback device",
      context);
  registerContextNode<SetSpeedScaleNode>(
      registry, "SetSpeedScale",
      "Sets the fraction of the nominal speeds that later motions and jogs use; SUCCESS", context);
}

}  // namespace laserbt::laser
