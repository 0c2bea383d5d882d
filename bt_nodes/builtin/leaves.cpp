// Standard leaf nodes: AlwaysSuccess, AlwaysFailure, Sleep, SetBlackboard, Script, ScriptCondition.

#include <chrono>

#include "bt_nodes/builtin/builtin_nodes.h"
#include "bt_nodes/script_environment.h"

namespace laserbt::bt::builtin {
namespace {

template <NodeStatus result>
class ConstantNode final : public SyncActionNode {
 public:
  using SyncActionNode::SyncActionNode;
  static PortsList providedPorts() { return {}; }

 protected:
  NodeStatus onTick() override { return result; }
};

class SleepNode final : public StatefulActionNode {
 public:
  using StatefulActionNode::StatefulActionNode;
  static PortsList providedPorts() {
    return {checked(InputPort<int>("msec", "how long to wait [ms]"), nonNegativeInt)};
  }

 protected:
  NodeStatus onStart() override {
    const auto ms = getInput<int>("msec");
    if (!ms) throw NodeError(path(), ms.error());
    if (*ms < 0) throw NodeError(path(), "msec must not be negative, not " + std::to_string(*ms));
    deadline_ = now() + std::chrono::milliseconds(*ms);
    return *ms == 0 ? NodeStatus::Success : NodeStatus::Running;
  }
  NodeStatus onRunning() override {
    return now() >= deadline_ ? NodeStatus::Success : NodeStatus::Running;
  }
  void onHalted() override {}

 private:
  Timestamp deadline_{0};
};

class SetBlackboardNode final : public SyncActionNode {
 public:
  explicit SetBlackboardNode(NodeConfig config) : SyncActionNode(std::move(config)) {
    const PortBinding* key = port("output_key");
    const std::string& text = key->text;
    key_ = std::string(blackboardKey(text).value_or(text));
    if (key_.empty()) throw NodeError(path(), "output_key must name a blackboard key");
  }
  static PortsList providedPorts() {
    return {
        InputPort<AnyType>("value", "value to write: a literal, or {key} to copy another entry"),
        InputPort<std::string>("output_key",
                               "the blackboard key to write (with or without braces)")};
  }

 protected:
  NodeStatus onTick() override {
    const PortBinding* value = port("value");
    std::any v = value->entry ? value->entry->getAny() : value->literal;
    if (!v.has_value()) throw NodeError(path(), "value " + value->text + " has no value yet");
    Entry& target = blackboard().getOrCreateEntry(key_, typeInfo<AnyType>());
    std::string error;
    if (!target.setAny(std::move(v), &error))
      throw NodeError(path(), "output_key '" + key_ + "': " + error);
    return NodeStatus::Success;
  }

 private:
  std::string key_;
};

script::Script parseScriptPort(const TreeNode& node, const char* port) {
  const auto code = node.getInput<std::string>(port);
  if (!code) throw NodeError(node.path(), code.error());
  auto parsed = script::Script::parse(*code);
  if (auto* e = std::get_if<script::ParseError>(&parsed)) {
    throw NodeError(node.path(), "script '" + *code + "', column " + std::to_string(e->column) +
                                     ": " + e->message);
  }
  return std::get<script::Script>(std::move(parsed));
}

class ScriptNode final : public SyncActionNode {
 public:
  explicit ScriptNode(NodeConfig config)
      : SyncActionNode(std::move(config)), script_(parseScriptPort(*this, "code")) {}
  static PortsList providedPorts() {
    return {ScriptPort("code", "statements to run, e.g. count += 1")};
  }

 protected:
  NodeStatus onTick() override {
    evaluateOrThrow(script_, blackboard(), &cache_);
    return NodeStatus::Success;
  }

 private:
  script::Script script_;
  EntryCache cache_;
};

class ScriptConditionNode final : public ConditionNode {
 public:
  explicit ScriptConditionNode(NodeConfig config)
      : ConditionNode(std::move(config)), script_(parseScriptPort(*this, "code")) {}
  static PortsList providedPorts() {
    return {ScriptPort("code", "expression; SUCCESS when it holds, e.g. count >= 3")};
  }

 protected:
  NodeStatus tick() override {
    return script::isTruthy(evaluateOrThrow(script_, blackboard(), &cache_)) ? NodeStatus::Success
                                                                             : NodeStatus::Failure;
  }

 private:
  script::Script script_;
  EntryCache cache_;
};

}  // namespace

void registerLeafNodes(NodeRegistry& r) {
  r.registerNode<ConstantNode<NodeStatus::Success>>("AlwaysSuccess", "Returns SUCCESS");
  r.registerNode<ConstantNode<NodeStatus::Failure>>("AlwaysFailure", "Returns FAILURE");
  r.registerNode<SleepNode>("Sleep", "RUNNING for msec, then SUCCESS");
  r.registerNode<SetBlackboardNode>("SetBlackboard", "Writes value into the entry output_key");
  r.registerNode<ScriptNode>("Script", "Runs a script; SUCCESS unless it cannot be evaluated");
  r.registerNode<ScriptConditionNode>("ScriptCondition", "SUCCESS when the script's value holds");
}

}  // namespace laserbt::bt::builtin

namespace laserbt::bt {

void registerBuiltinNodes(NodeRegistry& registry) {
  builtin::registerControlNodes(registry);
  builtin::registerDecoratorNodes(registry);
  builtin::registerLeafNodes(registry);
}

}  // namespace laserbt::bt
