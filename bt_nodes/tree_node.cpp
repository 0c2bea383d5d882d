#include "bt_nodes/tree_node.h"

#include "bt_nodes/script_environment.h"
#include "bt_nodes/script_hooks.h"

namespace laserbt::bt {

TreeNode::TreeNode(NodeConfig config) : config_(std::move(config)) {
  if (!config_.clock)
    throw std::invalid_argument("node '" + config_.path + "' was built without a clock");
  if (!config_.blackboard) {
    throw std::invalid_argument("node '" + config_.path + "' was built without a blackboard");
  }
}

TreeNode::~TreeNode() = default;

void TreeNode::setStatus(NodeStatus status) {
  const NodeStatus previous = status_;
  if (previous == status) return;
  status_ = status;
  if (observers_ && !observers_->items.empty()) {
    const StatusChange change{now(), this, previous, status};
    for (const auto& [id, observer] : observers_->items) observer(change);
  }
}

void TreeNode::resetStatus() { setStatus(NodeStatus::Idle); }

NodeStatus TreeNode::executeTick() {
  try {
    if (config_.hooks) {
      if (const auto forced = checkPreconditions()) {
        runPostconditions(*forced);
        setStatus(*forced);
        return *forced;
      }
    }
    const NodeStatus result = tick();
    if (result == NodeStatus::Idle) throw NodeError(path(), "tick() returned IDLE");
    if (config_.hooks) runPostconditions(result);
    setStatus(result);
    return result;
  } catch (const NodeError&) {
    throw;
  } catch (const std::exception& e) {
    throw NodeError(path(), e.what());
  }
}

void TreeNode::haltNode() {
  if (status_ == NodeStatus::Running) {
    halt();
    if (config_.hooks) runHaltedHook();
  }
  setStatus(NodeStatus::Idle);
}

std::optional<NodeStatus> TreeNode::checkPreconditions() {
  const ScriptHooks& hooks = *config_.hooks;
  auto holds = [&](Hook h) {
    return script::isTruthy(evaluateOrThrow(*hooks[h], blackboard(), &hooks.cache));
  };
  if (status_ != NodeStatus::Running) {
    if (hooks[Hook::FailureIf] && holds(Hook::FailureIf)) return NodeStatus::Failure;
    if (hooks[Hook::SuccessIf] && holds(Hook::SuccessIf)) return NodeStatus::Success;
    if (hooks[Hook::SkipIf] && holds(Hook::SkipIf)) return NodeStatus::Skipped;
  }
  if (hooks[Hook::While] && !holds(Hook::While)) {
    if (status_ == NodeStatus::Running) haltNode();
    return NodeStatus::Skipped;
  }
  return std::nullopt;
}

void TreeNode::runPostconditions(NodeStatus status) {
  const ScriptHooks& hooks = *config_.hooks;
  auto run = [&](Hook h) {
    if (hooks[h]) evaluateOrThrow(*hooks[h], blackboard(), &hooks.cache);
  };
  if (status == NodeStatus::Success) run(Hook::OnSuccess);
  if (status == NodeStatus::Failure) run(Hook::OnFailure);
  if (isCompleted(status)) run(Hook::Post);
}

void TreeNode::runHaltedHook() {
  if (const auto& s = (*config_.hooks)[Hook::OnHalted])
    evaluateOrThrow(*s, blackboard(), &config_.hooks->cache);
}

const PortBinding* TreeNode::port(std::string_view name) const {
  for (const auto& b : config_.ports) {
    if (b.info->name == name) return &b;
  }
  return nullptr;
}

Expected<std::any> TreeNode::readPort(std::string_view name) const {
  const PortBinding* b = port(name);
  if (!b) return Error{"'" + registrationId() + "' has no port '" + std::string(name) + "'"};
  if (b->info->direction == PortDirection::Output) {
    return Error{"port '" + std::string(name) + "' is an output"};
  }
  if (b->entry) {
    std::any v = b->entry->getAny();
    if (!v.has_value()) {
      return Error{"port '" + std::string(name) + "' reads " + b->text +
                   ", which has no value yet"};
    }
    return v;
  }
  if (!b->literal.has_value()) return Error{"port '" + std::string(name) + "' is not set"};
  return b->literal;
}

Entry* TreeNode::outputEntry(std::string_view name, std::string* error) const {
  const PortBinding* b = port(name);
  if (!b) {
    *error = "'" + registrationId() + "' has no port '" + std::string(name) + "'";
    return nullptr;
  }
  if (b->info->direction == PortDirection::Input) {
    *error = "port '" + std::string(name) + "' is an input";
    return nullptr;
  }
  if (!b->entry) {
    *error = "output port '" + std::string(name) + "' is not bound to a blackboard key";
    return nullptr;
  }
  return b->entry;
}

void TreeNode::forEach(const std::function<void(TreeNode&)>& fn) { fn(*this); }

NodeStatus SyncActionNode::tick() {
  const NodeStatus s = onTick();
  if (s == NodeStatus::Running) throw NodeError(path(), "a synchronous action returned RUNNING");
  return s;
}

NodeStatus StatefulActionNode::tick() {
  if (status() != NodeStatus::Running) return onStart();
  return onRunning();
}

void StatefulActionNode::halt() { onHalted(); }

NodeStatus SimpleConditionNode::tick() {
  const NodeStatus s = fn_(*this);
  if (s == NodeStatus::Running) throw NodeError(path(), "a condition returned RUNNING");
  return s;
}

void ControlNode::forEach(const std::function<void(TreeNode&)>& fn) {
  fn(*this);
  for (auto& c : children_) c->forEach(fn);
}

void ControlNode::halt() { haltChildren(); }

void ControlNode::haltChildren(std::size_t from) {
  for (std::size_t i = from; i < children_.size(); ++i) children_[i]->haltNode();
}

void ControlNode::resetChildren() {
  for (auto& c : children_) {
    if (c->status() == NodeStatus::Running) {
      c->haltNode();
    } else {
      c->resetStatus();
    }
  }
}

void DecoratorNode::forEach(const std::function<void(TreeNode&)>& fn) {
  fn(*this);
  if (child_) child_->forEach(fn);
}

void DecoratorNode::halt() { haltChild(); }

NodeStatus SubTreeNode::tick() {
  const NodeStatus s = child_->executeTick();
  if (s != NodeStatus::Running) child_->resetStatus();
  return s;
}

}  // namespace laserbt::bt
