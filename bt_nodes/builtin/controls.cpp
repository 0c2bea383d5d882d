// Control nodes with BehaviorTree.CPP v4 semantics. SKIPPED children are passed over; a control
// whose children were all skipped is itself SKIPPED.

#include <string>

#include "bt_nodes/builtin/builtin_nodes.h"

namespace laserbt::bt::builtin {
namespace {

// Sequence and Fallback differ only in which child status ends them; `stop_on` is FAILURE for a
// sequence and SUCCESS for a fallback.
template <NodeStatus stop_on, bool memory>
class OrderedNode final : public ControlNode {
 public:
  using ControlNode::ControlNode;
  static PortsList providedPorts() { return {}; }

 protected:
  NodeStatus tick() override {
    constexpr NodeStatus done_all =
        stop_on == NodeStatus::Failure ? NodeStatus::Success : NodeStatus::Failure;
    if (status() == NodeStatus::Idle) all_skipped_ = true;
    while (current_ < children_.size()) {
      const NodeStatus s = children_[current_]->executeTick();
      if (s == NodeStatus::Running) return s;
      if (s != NodeStatus::Skipped) all_skipped_ = false;
      if (s == stop_on) {
        if (memory) {
          // The failed (sequence) child is retried on the next tick; earlier ones are not.
          for (std::size_t i = 0; i <= current_; ++i) children_[i]->resetStatus();
        } else {
          resetChildren();
          current_ = 0;
        }
        return s;
      }
      ++current_;
    }
    resetChildren();
    current_ = 0;
    return all_skipped_ ? NodeStatus::Skipped : done_all;
  }

  void halt() override {
    if (!memory) current_ = 0;
    ControlNode::halt();
  }

 private:
  std::size_t current_ = 0;
  bool all_skipped_ = true;
};

// ReactiveSequence / ReactiveFallback: every tick starts again from the first child; a child that
// returns RUNNING halts the children after it.
template <NodeStatus stop_on>
class ReactiveNode final : public ControlNode {
 public:
  using ControlNode::ControlNode;
  static PortsList providedPorts() { return {}; }

 protected:
  NodeStatus tick() override {
    constexpr NodeStatus done_all =
        stop_on == NodeStatus::Failure ? NodeStatus::Success : NodeStatus::Failure;
    bool all_skipped = true;
    for (std::size_t i = 0; i < children_.size(); ++i) {
      const NodeStatus s = children_[i]->executeTick();
      if (s == NodeStatus::Running) {
        haltChildren(i + 1);
        return s;
      }
      if (s == stop_on) {
        resetChildren();
        return s;
      }
      if (s != NodeStatus::Skipped) all_skipped = false;
    }
    resetChildren();
    return all_skipped ? NodeStatus::Skipped : done_all;
  }
};

class ParallelNode final : public ControlNode {
 public:
  explicit ParallelNode(NodeConfig config) : ControlNode(std::move(config)) {}
  static PortsList providedPorts() {
    return {
        InputPort<int>("success_count", -1,
                       "children that must succeed; negative counts from the number of children "
                       "(-1: all)"),
        InputPort<int>("failure_count", 1,
                       "children that must fail for the node to fail; negative counts from the "
                       "number of children")};
  }

 protected:
  NodeStatus tick() override {
    const int n = static_cast<int>(children_.size());
    const int success_needed = threshold("success_count", n);
    const int failure_needed = threshold("failure_count", n);
    if (status() == NodeStatus::Idle) completed_.assign(children_.size(), NodeStatus::Idle);
    int successes = 0, failures = 0, skipped = 0;
    for (std::size_t i = 0; i < children_.size(); ++i) {
      if (completed_[i] == NodeStatus::Idle) {
        const NodeStatus s = children_[i]->executeTick();
        if (s != NodeStatus::Running) completed_[i] = s;
      }
      successes += completed_[i] == NodeStatus::Success;
      failures += completed_[i] == NodeStatus::Failure;
      skipped += completed_[i] == NodeStatus::Skipped;
    }
    const int active = n - skipped;
    if (successes >= success_needed) return finish(NodeStatus::Success);
    if (failures >= failure_needed || active - failures < success_needed) {
      return skipped == n ? finish(NodeStatus::Skipped) : finish(NodeStatus::Failure);
    }
    return NodeStatus::Running;
  }

  void halt() override {
    completed_.clear();
    ControlNode::halt();
  }

 private:
  int threshold(const char* port, int n) const {
    const int v = getInput<int>(port).value_or(-1);
    const int t = v < 0 ? n + v + 1 : v;
    if (t < 0 || t > n) {
      throw NodeError(path(), std::string(port) + " = " + std::to_string(v) + " does not fit " +
                                  std::to_string(n) + " children");
    }
    return t;
  }
  NodeStatus finish(NodeStatus s) {
    resetChildren();
    completed_.clear();
    return s;
  }

  std::vector<NodeStatus> completed_;
};

// IfThenElse: the first child is the condition, ticked once per run; then the second or the
// third child (FAILURE when there is no third).
class IfThenElseNode final : public ControlNode {
 public:
  using ControlNode::ControlNode;
  static PortsList providedPorts() { return {}; }

 protected:
  NodeStatus tick() override {
    if (branch_ == 0) {
      const NodeStatus c = children_[0]->executeTick();
      if (c == NodeStatus::Running) return c;
      if (c == NodeStatus::Skipped) {
        resetChildren();
        return c;
      }
      branch_ = c == NodeStatus::Success ? 1 : 2;
      if (branch_ == 2 && children_.size() < 3) {
        resetChildren();
        branch_ = 0;
        return NodeStatus::Failure;
      }
    }
    const NodeStatus s = children_[branch_]->executeTick();
    if (s == NodeStatus::Running) return s;
    resetChildren();
    branch_ = 0;
    return s;
  }
  void halt() override {
    branch_ = 0;
    ControlNode::halt();
  }

 private:
  std::size_t branch_ = 0;
};

// WhileDoElse: the condition is ticked on every tick; when its answer changes, the branch that
// was running is halted.
class WhileDoElseNode final : public ControlNode {
 public:
  using ControlNode::ControlNode;
  static PortsList providedPorts() { return {}; }

 protected:
  NodeStatus tick() override {
    const NodeStatus c = children_[0]->executeTick();
    if (c == NodeStatus::Running) return c;
    if (c == NodeStatus::Skipped) {
      resetChildren();
      return c;
    }
    std::size_t branch = c == NodeStatus::Success ? 1 : 2;
    const std::size_t other = branch == 1 ? 2 : 1;
    if (other < children_.size()) children_[other]->haltNode();
    if (branch >= children_.size()) {
      resetChildren();
      return NodeStatus::Failure;
    }
    const NodeStatus s = children_[branch]->executeTick();
    if (s == NodeStatus::Running) return s;
    resetChildren();
    return s;
  }
};

// SwitchN: `variable` is compared with case_1..case_N (as numbers when both are numeric, as
// text otherwise); the matching child runs, or the last child when none matches.
template <int N>
class SwitchNode final : public ControlNode {
 public:
  using ControlNode::ControlNode;
  static PortsList providedPorts() {
    PortsList ports{InputPort<std::string>("variable", "value to compare with each case")};
    for (int i = 1; i <= N; ++i) {
      ports.push_back(InputPort<std::string>("case_" + std::to_string(i),
                                             "value that selects child " + std::to_string(i)));
    }
    return ports;
  }

 protected:
  NodeStatus tick() override {
    std::size_t selected = N;  // default child
    if (const auto var = getInput<std::string>("variable")) {
      for (int i = 0; i < N; ++i) {
        const auto c = getInput<std::string>(kCasePorts[i]);
        if (c && same(*var, *c)) {
          selected = static_cast<std::size_t>(i);
          break;
        }
      }
    }
    if (running_ != kNone && running_ != selected) children_[running_]->haltNode();
    const NodeStatus s = children_[selected]->executeTick();
    if (s == NodeStatus::Running) {
      running_ = selected;
      return s;
    }
    running_ = kNone;
    resetChildren();
    return s;
  }
  void halt() override {
    running_ = kNone;
    ControlNode::halt();
  }

 private:
  static constexpr std::size_t kNone = static_cast<std::size_t>(-1);
  static inline const std::array<std::string, 6> kCasePorts = {"case_1", "case_2", "case_3",
                                                               "case_4", "case_5", "case_6"};
  static bool same(const std::string& a, const std::string& b) {
    if (a == b) return true;
    try {
      return Convert<double>::fromString(a) == Convert<double>::fromString(b);
    } catch (const std::invalid_argument&) {
      return false;
    }
  }
  std::size_t running_ = kNone;
};

}  // namespace

void registerControlNodes(NodeRegistry& r) {
  r.registerNode<OrderedNode<NodeStatus::Failure, false>>(
      "Sequence", "Ticks children in order; fails as soon as one fails, succeeds when all succeed");
  r.registerNode<OrderedNode<NodeStatus::Failure, true>>(
      "SequenceWithMemory", "Like Sequence, but after a failure resumes from the failed child");
  r.registerNode<ReactiveNode<NodeStatus::Failure>>(
      "ReactiveSequence", "Re-checks every child from the first on each tick; halts later ones");
  r.registerNode<OrderedNode<NodeStatus::Success, false>>(
      "Fallback", "Ticks children in order until one succeeds; fails when all fail");
  r.registerNode<ReactiveNode<NodeStatus::Success>>(
      "ReactiveFallback", "Fallback that re-checks every child from the first on each tick");
  r.registerNode<ParallelNode>("Parallel", "Ticks all children; succeeds or fails by counts");
  r.setCheck("Parallel", [](const StaticNode& node) -> std::string {
    for (const char* port : {"success_count", "failure_count"}) {
      const std::string* text = node.literal(port);
      if (!text) continue;
      int v = 0;
      try {
        v = Convert<int>::fromString(*text);
      } catch (const std::invalid_argument&) {
        continue;  // reported as a port error
      }
      const int threshold = v < 0 ? node.children + v + 1 : v;
      if (threshold < 0 || threshold > node.children) {
        return std::string(port) + " = " + std::to_string(v) + " does not fit " +
               std::to_string(node.children) + (node.children == 1 ? " child" : " children");
      }
    }
    return {};
  });
  r.registerNode<IfThenElseNode>("IfThenElse", "if child 1 succeeds run child 2, else child 3",
                                 ChildCount{2, 3});
  r.registerNode<WhileDoElseNode>("WhileDoElse",
                                  "Reactive IfThenElse: the condition is re-checked on every tick",
                                  ChildCount{2, 3});
  r.registerNode<SwitchNode<2>>("Switch2", "Runs the child whose case matches `variable`",
                                ChildCount{3, 3});
  r.registerNode<SwitchNode<3>>("Switch3", "Runs the child whose case matches `variable`",
                                ChildCount{4, 4});
  r.registerNode<SwitchNode<4>>("Switch4", "Runs the child whose case matches `variable`",
                                ChildCount{5, 5});
  r.registerNode<SwitchNode<5>>("Switch5", "Runs the child whose case matches `variable`",
                                ChildCount{6, 6});
  r.registerNode<SwitchNode<6>>("Switch6", "Runs the child whose case matches `variable`",
                                ChildCount{7, 7});
}

}  // namespace laserbt::bt::builtin
