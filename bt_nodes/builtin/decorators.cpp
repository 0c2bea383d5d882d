// Decorator nodes with BehaviorTree.CPP v4 names, ports and semantics. Waiting decorators read
// the tree's clock, so they run the same on simulated and on wall time.

#include <chrono>
#include <optional>

#include "bt_nodes/builtin/builtin_nodes.h"
#include "bt_nodes/script_environment.h"

namespace laserbt::bt::builtin {
namespace {

class InverterNode final : public DecoratorNode {
 public:
  using DecoratorNode::DecoratorNode;
  static PortsList providedPorts() { return {}; }

 protected:
  NodeStatus tick() override {
    const NodeStatus s = child_->executeTick();
    if (s == NodeStatus::Running || s == NodeStatus::Skipped) return s;
    child_->resetStatus();
    return s == NodeStatus::Success ? NodeStatus::Failure : NodeStatus::Success;
  }
};

template <NodeStatus forced>
class ForceNode final : public DecoratorNode {
 public:
  using DecoratorNode::DecoratorNode;
  static PortsList providedPorts() { return {}; }

 protected:
  NodeStatus tick() override {
    const NodeStatus s = child_->executeTick();
    if (s == NodeStatus::Running || s == NodeStatus::Skipped) return s;
    child_->resetStatus();
    return forced;
  }
};

std::string atLeastMinusOne(const std::any& value) {
  const int* v = std::any_cast<int>(&value);
  if (v && *v < -1) return "must be -1 (for ever) or more, not " + std::to_string(*v);
  return {};
}

std::string completionStatus(const std::any& value) {
  const std::string* s = std::any_cast<std::string>(&value);
  if (!s) return {};
  const auto status = parseNodeStatus(*s);
  if (status == NodeStatus::Success || status == NodeStatus::Failure ||
      status == NodeStatus::Skipped)
    return {};
  return "must be SUCCESS, FAILURE or SKIPPED, not '" + *s + "'";
}

// Repeat (repeat on SUCCESS) and RetryUntilSuccessful (repeat on FAILURE). A finite count loops
// within one tick while the child completes at once, as BehaviorTree.CPP does; an endless loop
// (-1) returns RUNNING after every cycle so a tick always ends.
template <NodeStatus again_on>
class LoopNode final : public DecoratorNode {
 public:
  using DecoratorNode::DecoratorNode;
  static PortsList providedPorts() {
    if constexpr (again_on == NodeStatus::Success) {
      return {checked(InputPort<int>("num_cycles", "times to run the child; -1 for ever"),
                      atLeastMinusOne)};
    } else {
      return {checked(InputPort<int>("num_attempts", "attempts before giving up; -1 for ever"),
                      atLeastMinusOne)};
    }
  }

 protected:
  NodeStatus tick() override {
    const auto n = getInput<int>(kPort);
    if (!n) throw NodeError(path(), n.error());
    if (*n < -1)
      throw NodeError(path(),
                      std::string(kPort) + " must be -1 or more, not " + std::to_string(*n));
    while (*n == -1 || count_ < *n) {
      const NodeStatus s = child_->executeTick();
      if (s == NodeStatus::Running) return s;
      child_->resetStatus();
      if (s == NodeStatus::Skipped) {
        count_ = 0;
        return s;
      }
      if (s != again_on) {
        count_ = 0;
        return s;
      }
      ++count_;
      if (*n == -1) return NodeStatus::Running;
    }
    count_ = 0;
    return again_on;
  }
  void halt() override {
    count_ = 0;
    DecoratorNode::halt();
  }

 private:
  static constexpr const char* kPort =
      again_on == NodeStatus::Success ? "num_cycles" : "num_attempts";
  int count_ = 0;
};

class KeepRunningUntilFailureNode final : public DecoratorNode {
 public:
  using DecoratorNode::DecoratorNode;
  static PortsList providedPorts() { return {}; }

 protected:
  NodeStatus tick() override {
    const NodeStatus s = child_->executeTick();
    if (s == NodeStatus::Failure || s == NodeStatus::Skipped) {
      child_->resetStatus();
      return s;
    }
    if (s == NodeStatus::Success) child_->resetStatus();
    return NodeStatus::Running;
  }
};

Duration millis(const TreeNode& node, const char* port) {
  const auto ms = node.getInput<int>(port);
  if (!ms) throw NodeError(node.path(), ms.error());
  if (*ms < 0)
    throw NodeError(node.path(),
                    std::string(port) + " must not be negative, not " + std::to_string(*ms));
  return std::chrono::milliseconds(*ms);
}

class TimeoutNode final : public DecoratorNode {
 public:
  using DecoratorNode::DecoratorNode;
  static PortsList providedPorts() {
    return {checked(InputPort<int>("msec", "the child fails when it runs longer than this [ms]"),
                    nonNegativeInt)};
  }

 protected:
  NodeStatus tick() override {
    if (status() != NodeStatus::Running) deadline_ = now() + millis(*this, "msec");
    if (now() >= deadline_) {
      child_->haltNode();
      return NodeStatus::Failure;
    }
    const NodeStatus s = child_->executeTick();
    if (s != NodeStatus::Running) child_->resetStatus();
    return s;
  }

 private:
  Timestamp deadline_{0};
};

class DelayNode final : public DecoratorNode {
 public:
  using DecoratorNode::DecoratorNode;
  static PortsList providedPorts() {
    return {checked(InputPort<int>("delay_msec", "wait this long before ticking the child [ms]"),
                    nonNegativeInt)};
  }

 protected:
  NodeStatus tick() override {
    if (status() != NodeStatus::Running) {
      start_ = now() + millis(*this, "delay_msec");
      child_started_ = false;
    }
    if (!child_started_) {
      if (now() < start_) return NodeStatus::Running;
      child_started_ = true;
    }
    const NodeStatus s = child_->executeTick();
    if (s != NodeStatus::Running) {
      child_->resetStatus();
      child_started_ = false;
    }
    return s;
  }
  void halt() override {
    child_started_ = false;
    DecoratorNode::halt();
  }

 private:
  Timestamp start_{0};
  bool child_started_ = false;
};

class RunOnceNode final : public DecoratorNode {
 public:
  using DecoratorNode::DecoratorNode;
  static PortsList providedPorts() {
    return {InputPort<bool>(
        "then_skip", true,
        "after the first run: true returns SKIPPED, false repeats the first result")};
  }

 protected:
  NodeStatus tick() override {
    if (result_) {
      const auto skip = getInput<bool>("then_skip");
      return skip.value_or(true) ? NodeStatus::Skipped : *result_;
    }
    const NodeStatus s = child_->executeTick();
    if (s == NodeStatus::Running) return s;
    child_->resetStatus();
    if (isCompleted(s)) result_ = s;
    return s;
  }

 private:
  std::optional<NodeStatus> result_;
};

class PreconditionNode final : public DecoratorNode {
 public:
  explicit PreconditionNode(NodeConfig config) : DecoratorNode(std::move(config)) {
    const auto code = getInput<std::string>("if");
    if (!code) throw NodeError(path(), code.error());
    auto parsed = script::Script::parse(*code);
    if (auto* e = std::get_if<script::ParseError>(&parsed)) {
      throw NodeError(path(), "script '" + *code + "': " + e->message);
    }
    script_.emplace(std::get<script::Script>(std::move(parsed)));
    const auto otherwise = getInput<std::string>("else");
    const auto status = parseNodeStatus(otherwise.value_or("FAILURE"));
    if (!status || *status == NodeStatus::Idle || *status == NodeStatus::Running) {
      throw NodeError(path(), "'else' " + completionStatus(otherwise.value_or("")));
    }
    else_ = *status;
  }
  static PortsList providedPorts() {
    return {ScriptPort("if", "condition script; the child runs only while it holds"),
            checked(InputPort<std::string>("else", "FAILURE",
                                           "status returned when the condition is false"),
                    completionStatus)};
  }

 protected:
  NodeStatus tick() override {
    if (status() != NodeStatus::Running &&
        !script::isTruthy(evaluateOrThrow(*script_, blackboard(), &cache_))) {
      return else_;
    }
    const NodeStatus s = child_->executeTick();
    if (s != NodeStatus::Running) child_->resetStatus();
    return s;
  }

 private:
  std::optional<script::Script> script_;
  EntryCache cache_;
  NodeStatus else_ = NodeStatus::Failure;
};

}  // namespace

void registerDecoratorNodes(NodeRegistry& r) {
  r.registerNode<InverterNode>("Inverter", "SUCCESS becomes FAILURE and FAILURE becomes SUCCESS");
  r.registerNode<ForceNode<NodeStatus::Success>>(
      "ForceSuccess", "Completes with SUCCESS whatever the child returns");
  r.registerNode<ForceNode<NodeStatus::Failure>>(
      "ForceFailure", "Completes with FAILURE whatever the child returns");
  r.registerNode<LoopNode<NodeStatus::Success>>(
      "Repeat", "Runs the child num_cycles times while it succeeds");
  r.registerNode<LoopNode<NodeStatus::Failure>>("RetryUntilSuccessful",
                                                "Retries a failing child up to num_attempts times");
  r.registerNode<KeepRunningUntilFailureNode>("KeepRunningUntilFailure",
                                              "Runs the child again until it fails");
  r.registerNode<TimeoutNode>("Timeout", "Halts the child and fails when it runs longer than msec");
  r.registerNode<DelayNode>("Delay", "Waits delay_msec, then ticks the child");
  r.registerNode<RunOnceNode>("RunOnce", "Runs the child only once");
  r.registerNode<PreconditionNode>("Precondition",
                                   "Runs the child only when the `if` script holds");
}

}  // namespace laserbt::bt::builtin
