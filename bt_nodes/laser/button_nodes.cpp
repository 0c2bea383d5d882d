// OnButton: a decorator that runs its child when the laser spot presses a paper-keyboard
// button (rests on it for `dwell`), in one of three ways (hold, toggle, step). While no press
// is under way it returns FAILURE, so a ReactiveFallback of buttons moves on to the next one.

#include <optional>
#include <string>

#include "bt_nodes/laser/laser_nodes.h"
#include "bt_nodes/laser/node_support.h"
#include "perception/dwell_tracker.h"

namespace laserbt::laser {
namespace {

enum class Mode { kHold, kToggle, kStep };

std::string modeRule(const std::any& value) { return oneOf(value, {"hold", "toggle", "step"}); }

class OnButtonNode final : public bt::DecoratorNode {
 public:
  OnButtonNode(bt::NodeConfig config, RobotContext* context)
      : DecoratorNode(std::move(config)), context_(context) {}

  static bt::PortsList providedPorts() {
    return {bt::InputPort<std::string>("button", "name of the button in the keyboard layout"),
            bt::checked(bt::InputPort<std::string>(
                            "mode", "hold",
                            "hold: the child runs while the spot stays on the button; toggle: a "
                            "press starts it, a second press stops it; step: a press runs it once"),
                        modeRule),
            bt::checked(bt::InputPort<double>("dwell", 1.0, "how long the spot must rest [s]"),
                        positiveDouble),
            bt::checked(bt::InputPort<double>(
                            "max_dropout", 0.2,
                            "longest run without any spot that does not end a dwell or a hold [s]"),
                        nonNegativeDouble),
            bt::checked(bt::InputPort<double>("max_age", 0.2,
                                              "an observation older than this is no spot [s]"),
                        positiveDouble)};
  }

 protected:
  bt::NodeStatus tick() override {
    RobotContext& context = requireContext(context_, *this);
    readPorts(context);
    const ObservationCursor::Step step = cursor_.next(context, max_age_, max_dropout_);
    const Where where = locate(step);
    if (where == Where::kOnButton) last_on_ = step.spot->stamp;
    switch (phase_) {
      case Phase::kWaitLeave:
        if (left(where, step)) rearm();
        return bt::NodeStatus::Failure;
      case Phase::kArmed:
        if (step.gap) tracker_->reset();
        if (!pressed(where, step)) return bt::NodeStatus::Failure;
        phase_ = Phase::kRunning;
        left_since_start_ = false;
        tracker_->reset();
        return runChild();
      case Phase::kRunning:
        return running(where, step);
    }
    return bt::NodeStatus::Failure;
  }

  void halt() override {
    DecoratorNode::halt();
    rearm();
  }

 private:
  enum class Where { kOnButton, kElsewhere, kNoSpot };
  enum class Phase { kArmed, kRunning, kWaitLeave };

  void readPorts(const RobotContext& context) {
    const auto button = requireInput<std::string>(*this, "button");
    const auto mode = requireInput<std::string>(*this, "mode");
    requireOneOf(*this, "mode", mode, {"hold", "toggle", "step"});
    perception::KeyDwellParams params;
    params.dwell_time_s = requirePositive(*this, "dwell");
    params.max_dropout_s = requireNonNegative(*this, "max_dropout");
    max_age_ = requirePositive(*this, "max_age");
    max_dropout_ = params.max_dropout_s;
    layout_ = context.keyboardLayout();
    if (!layout_) throw bt::NodeError(path(), "no keyboard layout is configured");
    if (!layout_->find(button)) {
      std::string names;
      for (const auto& b : layout_->buttons) names += (names.empty() ? "" : ", ") + b.name;
      throw bt::NodeError(path(), "keyboard '" + layout_->name + "' has no button '" + button +
                                      "' (buttons: " + (names.empty() ? "none" : names) + ")");
    }
    const Mode m = mode == "hold" ? Mode::kHold : mode == "toggle" ? Mode::kToggle : Mode::kStep;
    if (phase_ == Phase::kRunning && (m != mode_ || button != button_)) {
      throw bt::NodeError(path(), "'button' and 'mode' must not change while the child runs");
    }
    mode_ = m;
    if (!tracker_ || button != button_ || params.dwell_time_s != params_.dwell_time_s ||
        params.max_dropout_s != params_.max_dropout_s) {
      tracker_.emplace(params);
      params_ = params;
      button_ = button;
    }
  }

  Where locate(const ObservationCursor::Step& step) const {
    if (!step.spot) return Where::kNoSpot;
    return layout_->buttonAt(step.spot->point) == button_ ? Where::kOnButton : Where::kElsewhere;
  }

  /// The spot has left the button: seen elsewhere, or gone for longer than max_dropout.
  bool left(Where where, const ObservationCursor::Step& step) const {
    if (where == Where::kElsewhere) return true;
    return where == Where::kNoSpot && (!last_on_ || toSeconds(step.now - *last_on_) > max_dropout_);
  }

  /// Feeds the dwell tracker (each camera frame once; our button or nothing) and says whether
  /// the press has completed.
  bool pressed(Where where, const ObservationCursor::Step& step) {
    if (step.retracted) tracker_->reset();  // the dwell so far was on a steady light
    if (step.spot && !step.is_new) return false;  // this frame was counted already
    std::optional<std::string> key;
    if (where == Where::kOnButton) key = button_;
    return tracker_->update(key, step.feedTime()).has_value() && where == Where::kOnButton;
  }

  bt::NodeStatus running(Where where, const ObservationCursor::Step& step) {
    switch (mode_) {
      case Mode::kHold:
        // Seen elsewhere: at once; no spot: after max_dropout; what held the button was a
        // steady light after all: at once.
        if (step.retracted || left(where, step)) {
          haltChild();
          rearm();
          return bt::NodeStatus::Failure;
        }
        return runChild();
      case Mode::kToggle:
        if (!left_since_start_) {
          left_since_start_ = left(where, step);
          if (left_since_start_) tracker_->reset();
        } else if (pressed(where, step)) {
          haltChild();
          phase_ = Phase::kWaitLeave;
          return bt::NodeStatus::Success;
        }
        return runChild();
      case Mode::kStep:
        if (!left_since_start_) left_since_start_ = left(where, step);
        return runChild();
    }
    return bt::NodeStatus::Failure;
  }

  /// Ticks the running child; on completion decides whether a new press needs the spot to
  /// leave the button first.
  bt::NodeStatus runChild() {
    const bt::NodeStatus s = child_->executeTick();
    if (s == bt::NodeStatus::Running) return s;
    child_->resetStatus();
    if (s == bt::NodeStatus::Skipped) {  // a child that did not run does not consume the press
      rearm();
      return s;
    }
    if (left_since_start_ && mode_ == Mode::kStep) {
      rearm();
    } else {
      phase_ = Phase::kWaitLeave;
    }
    return s;
  }

  void rearm() {
    phase_ = Phase::kArmed;
    left_since_start_ = false;
    if (tracker_) tracker_->reset();
  }

  RobotContext* context_;
  std::shared_ptr<const perception::KeyboardLayout> layout_;
  std::optional<perception::KeyDwellTracker> tracker_;
  perception::KeyDwellParams params_;
  std::string button_;
  Mode mode_ = Mode::kHold;
  double max_age_ = 0.2;
  double max_dropout_ = 0.2;
  Phase phase_ = Phase::kArmed;
  bool left_since_start_ = false;     ///< toggle/step: the spot left the button after the press
  std::optional<Timestamp> last_on_;  ///< stamp of the last frame with the spot on the button
  ObservationCursor cursor_;
};

}  // namespace

void registerButtonNodes(bt::NodeRegistry& registry, RobotContext* context) {
  registerContextNode<OnButtonNode>(
      registry, "OnButton",
      "Runs its child when the laser spot presses `button` (rests on it for `dwell`); FAILURE "
      "while waiting for a press. mode=hold: ticks the child while the spot stays on the button "
      "and returns its status; the spot seen elsewhere halts the child at once (FAILURE), no "
      "spot at all is tolerated for max_dropout. mode=toggle: a press starts the child, which "
      "runs (RUNNING) wherever the spot is until a second press after the spot left the button "
      "(child halted, SUCCESS) or until it ends (its status). mode=step: a press runs the child "
      "once to completion (RUNNING meanwhile, then its status). After the child ends, a new "
      "press needs the spot to leave the button first",
      context);
}

}  // namespace laserbt::laser
