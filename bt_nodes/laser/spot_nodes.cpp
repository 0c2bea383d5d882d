// Conditions on the laser spot: seen, resting on a point, on the keyboard, resting on a button,
// inside the workspace. They read RobotContext::latestObservation() and count only fresh
// observations (present, acquired within max_age), so a frozen camera never looks like a
// spot held still. Dwell conditions feed each camera frame to their tracker once.

#include <cmath>
#include <memory>
#include <optional>
#include <string>

#include "bt_nodes/laser/laser_nodes.h"
#include "bt_nodes/laser/node_support.h"
#include "perception/dwell_tracker.h"

namespace laserbt::laser {
namespace {

bt::PortInfo maxAgePort() {
  return bt::checked(
      bt::InputPort<double>("max_age", 0.2, "an observation older than this is no spot [s]"),
      positiveDouble);
}

bt::PortInfo dropoutPort(double default_s) {
  return bt::checked(
      bt::InputPort<double>("max_dropout", default_s,
                            "longest run without the spot that does not end the dwell [s]"),
      nonNegativeDouble);
}

/// The layout, or a NodeError when the node needs one and none is configured.
std::shared_ptr<const perception::KeyboardLayout> requireLayout(const RobotContext& context,
                                                                const bt::TreeNode& node) {
  auto layout = context.keyboardLayout();
  if (!layout) throw bt::NodeError(node.path(), "no keyboard layout is configured");
  return layout;
}

std::string buttonNames(const perception::KeyboardLayout& layout) {
  std::string out;
  for (const auto& b : layout.buttons) out += (out.empty() ? "" : ", ") + b.name;
  return out.empty() ? "none" : out;
}

class SpotSeenNode final : public bt::ConditionNode {
 public:
  SpotSeenNode(bt::NodeConfig config, RobotContext* context)
      : ConditionNode(std::move(config)), context_(context) {}
  static bt::PortsList providedPorts() {
    return {maxAgePort(), bt::OutputPort<bt::Vector3>("point", "where the spot is [m, base_link]")};
  }

 protected:
  bt::NodeStatus tick() override {
    RobotContext& context = requireContext(context_, *this);
    const auto spot = freshSpot(context, requirePositive(*this, "max_age"));
    if (!spot) return bt::NodeStatus::Failure;
    writeOutput(*this, "point", toVector3(spot->point));
    return bt::NodeStatus::Success;
  }

 private:
  RobotContext* context_;
};

class SpotStableNode final : public bt::ConditionNode {
 public:
  SpotStableNode(bt::NodeConfig config, RobotContext* context)
      : ConditionNode(std::move(config)), context_(context) {}
  static bt::PortsList providedPorts() {
    return {
        bt::checked(bt::InputPort<double>("radius", 0.04,
                                          "the spot must stay within this of the dwell's mean [m]"),
                    positiveDouble),
        bt::checked(bt::InputPort<double>("duration", 3.0, "how long the spot must rest [s]"),
                    positiveDouble),
        dropoutPort(0.5), maxAgePort(),
        bt::OutputPort<bt::Vector3>("point", "the dwell point: mean of the dwell [m, base_link]")};
  }

 protected:
  bt::NodeStatus tick() override {
    RobotContext& context = requireContext(context_, *this);
    perception::DwellParams params;
    params.radius_m = requirePositive(*this, "radius");
    params.dwell_time_s = requirePositive(*this, "duration");
    params.max_dropout_s = requireNonNegative(*this, "max_dropout");
    const double max_age = requirePositive(*this, "max_age");
    if (!tracker_ || params.radius_m != params_.radius_m ||
        params.dwell_time_s != params_.dwell_time_s ||
        params.max_dropout_s != params_.max_dropout_s) {
      tracker_.emplace(params);  // ports bound to the blackboard may change between ticks
      params_ = params;
      confirmed_ = false;
    }
    const ObservationCursor::Step step = cursor_.next(context, max_age, params.max_dropout_s);
    if (step.gap) tracker_->reset();
    if (step.spot && step.is_new) {
      // The dwell completes only on a frame that sees the spot; a dropout after that is
      // tolerated like one during the dwell.
      if (tracker_->update(*step.spot, step.feedTime()).stable) confirmed_ = true;
    } else if (!step.spot) {
      perception::SpotObservation none;
      none.retractions = step.retractions;  // a retraction ends the dwell, spot or not
      tracker_->update(none, step.now);
    }
    const perception::DwellState& state = tracker_->state();
    if (!state.stable) confirmed_ = false;
    if (!confirmed_) return bt::NodeStatus::Failure;
    writeOutput(*this, "point", toVector3(state.point));
    return bt::NodeStatus::Success;
  }

 private:
  RobotContext* context_;
  std::optional<perception::DwellTracker> tracker_;
  perception::DwellParams params_;
  bool confirmed_ = false;  ///< the dwell became stable on a frame with the spot
  ObservationCursor cursor_;
};

/// True when `p_Base` [m, base_link] lies within the layout's plane tolerance and inside a
/// button grown by `margin` [m] on every side.
bool onKeyboard(const perception::KeyboardLayout& layout, const Eigen::Vector3d& p_Base,
                double margin) {
  const Eigen::Vector3d p = layout.X_BaseKeyboard.inverse() * p_Base;
  if (!(std::abs(p.z()) <= layout.plane_tolerance_m)) return false;  // also rejects NaN
  for (const auto& b : layout.buttons) {
    if (std::abs(p.x() - b.center.x()) <= 0.5 * b.width + margin &&
        std::abs(p.y() - b.center.y()) <= 0.5 * b.height + margin) {
      return true;
    }
  }
  return false;
}

class SpotOnKeyboardNode final : public bt::ConditionNode {
 public:
  SpotOnKeyboardNode(bt::NodeConfig config, RobotContext* context)
      : ConditionNode(std::move(config)), context_(context) {}
  static bt::PortsList providedPorts() {
    return {maxAgePort(),
            bt::checked(bt::InputPort<double>("margin", 0.0,
                                              "counts points this far around the buttons [m]"),
                        nonNegativeDouble),
            bt::OutputPort<std::string>("button", "the button under the spot, or \"\"")};
  }

 protected:
  bt::NodeStatus tick() override {
    RobotContext& context = requireContext(context_, *this);
    const double max_age = requirePositive(*this, "max_age");
    const double margin = requireNonNegative(*this, "margin");
    const auto layout = context.keyboardLayout();
    const auto spot = freshSpot(context, max_age);
    const bool on = layout && spot && onKeyboard(*layout, spot->point, margin);
    std::string button;
    if (on) button = layout->buttonAt(spot->point).value_or("");
    writeOutput(*this, "button", button);
    return on ? bt::NodeStatus::Success : bt::NodeStatus::Failure;
  }

 private:
  RobotContext* context_;
};

class SpotInButtonNode final : public bt::ConditionNode {
 public:
  SpotInButtonNode(bt::NodeConfig config, RobotContext* context)
      : ConditionNode(std::move(config)), context_(context) {}
  static bt::PortsList providedPorts() {
    return {bt::InputPort<std::string>("button", "name of the button in the keyboard layout"),
            bt::checked(bt::InputPort<double>("dwell", 1.0, "how long the spot must rest [s]"),
                        positiveDouble),
            dropoutPort(0.5), maxAgePort()};
  }

 protected:
  bt::NodeStatus tick() override {
    RobotContext& context = requireContext(context_, *this);
    const auto button = requireInput<std::string>(*this, "button");
    perception::KeyDwellParams params;
    params.dwell_time_s = requirePositive(*this, "dwell");
    params.max_dropout_s = requireNonNegative(*this, "max_dropout");
    const double max_age = requirePositive(*this, "max_age");
    const auto layout = requireLayout(context, *this);
    if (!layout->find(button)) {
      throw bt::NodeError(path(), "keyboard '" + layout->name + "' has no button '" + button +
                                      "' (buttons: " + buttonNames(*layout) + ")");
    }
    if (!tracker_ || button != button_ || params.dwell_time_s != params_.dwell_time_s ||
        params.max_dropout_s != params_.max_dropout_s) {
      tracker_.emplace(params);
      params_ = params;
      button_ = button;
    }
    const ObservationCursor::Step step = cursor_.next(context, max_age, params.max_dropout_s);
    if (step.gap || step.retracted) {
      tracker_->reset();  // a retraction: the dwell so far was on a steady light
      stable_ = false;
    }
    const bool on_button = step.spot && layout->buttonAt(step.spot->point) == button;
    if (step.spot && !on_button && stable_) {
      // Seen elsewhere after the press: the press is over, a new one needs a full dwell.
      tracker_->reset();
      stable_ = false;
      return bt::NodeStatus::Failure;
    }
    // The tracker hears only "our button" or nothing: a neighbour counts as a dropout.
    std::optional<std::string> key;
    if (on_button) key = button;
    if (!step.spot || step.is_new) {
      // The press completes only on a frame with the spot on the button; a dropout after that
      // is tolerated like one during the dwell.
      const bool dwelt = tracker_->update(key, step.feedTime()).has_value();
      stable_ = dwelt && (stable_ || on_button);
    }
    if (tracker_->currentKey().empty()) stable_ = false;
    return stable_ ? bt::NodeStatus::Success : bt::NodeStatus::Failure;
  }

 private:
  RobotContext* context_;
  std::optional<perception::KeyDwellTracker> tracker_;
  perception::KeyDwellParams params_;
  std::string button_;
  bool stable_ = false;
  ObservationCursor cursor_;
};

std::string regionCheck(const bt::StaticNode& node) {
  const std::string* lo = node.literal("min");
  const std::string* hi = node.literal("max");
  if (!lo || !hi) return {};
  try {
    const bt::Vector3 a = bt::Convert<bt::Vector3>::fromString(*lo);
    const bt::Vector3 b = bt::Convert<bt::Vector3>::fromString(*hi);
    if (a.x > b.x || a.y > b.y || a.z > b.z) {
      return "min '" + *lo + "' must not exceed max '" + *hi + "' on any axis";
    }
  } catch (const std::invalid_argument&) {
    // reported by the port check
  }
  return {};
}

class SpotInRegionNode final : public bt::ConditionNode {
 public:
  SpotInRegionNode(bt::NodeConfig config, RobotContext* context)
      : ConditionNode(std::move(config)), context_(context) {}
  static bt::PortsList providedPorts() {
    return {bt::checked(bt::InputPort<bt::Vector3>("min", bt::Vector3{0.15, -0.35, -0.02},
                                                   "lower corner of the box [m, base_link]"),
                        finiteVector3),
            bt::checked(bt::InputPort<bt::Vector3>("max", bt::Vector3{0.75, 0.35, 0.4},
                                                   "upper corner of the box [m, base_link]"),
                        finiteVector3),
            maxAgePort()};
  }

 protected:
  bt::NodeStatus tick() override {
    RobotContext& context = requireContext(context_, *this);
    const Eigen::Vector3d lo = toEigen(requireInput<bt::Vector3>(*this, "min"));
    const Eigen::Vector3d hi = toEigen(requireInput<bt::Vector3>(*this, "max"));
    const auto spot = freshSpot(context, requirePositive(*this, "max_age"));
    if (!spot) return bt::NodeStatus::Failure;
    const Eigen::Vector3d& p = spot->point;
    const bool inside = (p.array() >= lo.array()).all() && (p.array() <= hi.array()).all();
    return inside ? bt::NodeStatus::Success : bt::NodeStatus::Failure;
  }

 private:
  RobotContext* context_;
};

}  // namespace

void registerSpotNodes(bt::NodeRegistry& registry, RobotContext* context) {
  registerContextNode<SpotSeenNode>(
      registry, "SpotSeen",
      "SUCCESS while the camera sees a fresh laser spot (acquired within max_age); writes its "
      "position to `point`",
      context);
  registerContextNode<SpotStableNode>(
      registry, "SpotStable",
      "SUCCESS once the spot has rested within `radius` of its mean for `duration` (and while it "
      "still does), tolerating dropouts up to max_dropout; writes the dwell's mean to `point`. "
      "Stateful: a node not ticked for longer than max_dropout starts a new dwell",
      context);
  registerContextNode<SpotOnKeyboardNode>(
      registry, "SpotOnKeyboard",
      "SUCCESS while a fresh spot lies on the keyboard (on a button grown by `margin`, within "
      "the layout's plane tolerance); writes the button under it (or \"\") to `button`",
      context);
  registerContextNode<SpotInButtonNode>(
      registry, "SpotInButton",
      "SUCCESS once the spot has rested on `button` for `dwell` and is still on it (dropouts up "
      "to max_dropout tolerated); the spot seen elsewhere ends the press",
      context);
  registerContextNode<SpotInRegionNode>(
      registry, "SpotInRegion",
      "SUCCESS while a fresh spot lies inside the box min..max (base_link; default: the "
      "workspace)",
      context, regionCheck);
  registerButtonNodes(registry, context);
  registerGripperNodes(registry, context);
}

}  // namespace laserbt::laser
