#pragma once
// The node classes of the engine. A node reads and writes its ports, is ticked by its parent,
// and is halted when its parent no longer needs it. Ports are bound to literals or blackboard
// entries once, when the tree is built, so reading one on a tick is cheap.

#include <any>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "bt_nodes/blackboard.h"
#include "bt_nodes/expected.h"
#include "bt_nodes/ports.h"
#include "bt_nodes/status.h"
#include "core/clock.h"

namespace laserbt::bt {

class TreeNode;

/// One status change of one node, for loggers and monitors.
struct StatusChange {
  Timestamp time{0};
  const TreeNode* node = nullptr;
  NodeStatus from = NodeStatus::Idle;
  NodeStatus to = NodeStatus::Idle;
};
using StatusObserver = std::function<void(const StatusChange&)>;

/// The observers of one tree, each with the id its Subscription removes it by.
struct ObserverList {
  std::vector<std::pair<std::uint64_t, StatusObserver>> items;
  std::uint64_t next_id = 1;
};

/// A port as bound in one node instance.
struct PortBinding {
  const PortInfo* info = nullptr;  ///< the declared port (owned by the registry)
  std::string text;                ///< as written in the XML, or the default
  Entry* entry = nullptr;          ///< set when text is a blackboard reference "{key}"
  std::any literal;                ///< parsed value when text is a literal
};

struct ScriptHooks;  // pre- and post-condition scripts (_skipIf, _onSuccess, ...), see
                     // tree_node.cpp

/// Everything a node is built with.
struct NodeConfig {
  std::string registration_id;  ///< e.g. "Sequence"
  std::string name;             ///< the XML `name` attribute, or the ID
  std::string path;             ///< unique within the tree, e.g. "MainTree/Sequence/Sleep"
  int uid = 0;
  std::string file;  ///< where the node was declared
  int line = 0;
  Blackboard* blackboard = nullptr;  ///< the scope of the tree the node belongs to
  const Clock* clock = nullptr;
  std::vector<PortBinding> ports;
  std::shared_ptr<const ScriptHooks> hooks;  ///< null when the node has none
};

/// Thrown when a node fails in a way that is a bug or a setup mistake (a script that cannot be
/// evaluated, a port that cannot be read by a node that requires it). what() names the node path.
class NodeError : public std::runtime_error {
 public:
  NodeError(std::string path, const std::string& message)
      : std::runtime_error(path + ": " + message), path_(std::move(path)) {}
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

class TreeNode {
 public:
  explicit TreeNode(NodeConfig config);
  virtual ~TreeNode();
  TreeNode(const TreeNode&) = delete;
  TreeNode& operator=(const TreeNode&) = delete;

  virtual NodeKind kind() const = 0;

  /// Runs pre-conditions, tick() and post-conditions, and records the new status.
  NodeStatus executeTick();
  /// Stops a RUNNING node (calls halt() exactly once) and returns it to IDLE.
  void haltNode();
  /// Returns a completed or skipped node to IDLE without calling halt().
  void resetStatus();

  NodeStatus status() const { return status_; }
  const std::string& name() const { return config_.name; }
  const std::string& registrationId() const { return config_.registration_id; }
  const std::string& path() const { return config_.path; }
  int uid() const { return config_.uid; }
  const NodeConfig& config() const { return config_; }

  /// Reads an input (or in-out) port, converting to T. Error when the port is not declared,
  /// not set, or does not convert.
  template <class T>
  Expected<T> getInput(std::string_view port) const;
  /// Writes an output (or in-out) port bound to a blackboard key.
  template <class T>
  Status setOutput(std::string_view port, T value);
  /// The binding of a declared port; nullptr when not declared.
  const PortBinding* port(std::string_view name) const;

  /// Visits this node and all nodes below it, parents first.
  virtual void forEach(const std::function<void(TreeNode&)>& fn);

  void setObservers(const ObserverList* observers) { observers_ = observers; }

 protected:
  virtual NodeStatus tick() = 0;
  /// Called by haltNode() when the node is RUNNING. Stop whatever the node started.
  virtual void halt() {}

  void setStatus(NodeStatus status);
  Timestamp now() const { return config_.clock->now(); }
  Blackboard& blackboard() const { return *config_.blackboard; }

 private:
  Expected<std::any> readPort(std::string_view port) const;
  Entry* outputEntry(std::string_view port, std::string* error) const;
  std::optional<NodeStatus> checkPreconditions();
  void runPostconditions(NodeStatus status);
  void runHaltedHook();

  NodeConfig config_;
  NodeStatus status_ = NodeStatus::Idle;
  const ObserverList* observers_ = nullptr;
};

/// Leaf that does something. Kind: Action.
class ActionNodeBase : public TreeNode {
 public:
  using TreeNode::TreeNode;
  NodeKind kind() const override { return NodeKind::Action; }
};

/// An action that completes within one tick; returning RUNNING is an error.
class SyncActionNode : public ActionNodeBase {
 public:
  using ActionNodeBase::ActionNodeBase;

 protected:
  NodeStatus tick() final;
  virtual NodeStatus onTick() = 0;
};

/// An action that runs over several ticks: onStart() on the first tick, onRunning() on later
/// ones while RUNNING, onHalted() when halted while RUNNING.
class StatefulActionNode : public ActionNodeBase {
 public:
  using ActionNodeBase::ActionNodeBase;

 protected:
  NodeStatus tick() final;
  void halt() final;
  virtual NodeStatus onStart() = 0;
  virtual NodeStatus onRunning() = 0;
  virtual void onHalted() = 0;
};

/// Leaf that checks something; must not return RUNNING. Kind: Condition.
class ConditionNode : public TreeNode {
 public:
  using TreeNode::TreeNode;
  NodeKind kind() const override { return NodeKind::Condition; }
};

/// Node with one or more children. Kind: Control.
class ControlNode : public TreeNode {
 public:
  using TreeNode::TreeNode;
  NodeKind kind() const override { return NodeKind::Control; }
  void addChild(std::unique_ptr<TreeNode> child) { children_.push_back(std::move(child)); }
  std::size_t childrenCount() const { return children_.size(); }
  TreeNode& child(std::size_t i) { return *children_[i]; }
  void forEach(const std::function<void(TreeNode&)>& fn) override;

 protected:
  /// Halts every child (each RUNNING one exactly once) and resets the others.
  void halt() override;
  void haltChildren(std::size_t from = 0);
  void resetChildren();

  std::vector<std::unique_ptr<TreeNode>> children_;
};

/// Node with exactly one child. Kind: Decorator.
class DecoratorNode : public TreeNode {
 public:
  using TreeNode::TreeNode;
  NodeKind kind() const override { return NodeKind::Decorator; }
  void setChild(std::unique_ptr<TreeNode> child) { child_ = std::move(child); }
  TreeNode* child() { return child_.get(); }
  void forEach(const std::function<void(TreeNode&)>& fn) override;

 protected:
  void halt() override;
  void haltChild() { child_->haltNode(); }

  std::unique_ptr<TreeNode> child_;
};

/// The root of an instantiated BehaviorTree used through <SubTree>; its blackboard is the
/// child scope. Kind: SubTree.
class SubTreeNode final : public DecoratorNode {
 public:
  using DecoratorNode::DecoratorNode;
  NodeKind kind() const override { return NodeKind::SubTree; }
  /// ID of the BehaviorTree this instantiates.
  const std::string& subtreeId() const { return subtree_id_; }
  void setSubtreeId(std::string id) { subtree_id_ = std::move(id); }

 protected:
  NodeStatus tick() override;

 private:
  std::string subtree_id_;
};

/// Leaf whose behaviour is a function (for nodes registered without a class).
class SimpleActionNode final : public SyncActionNode {
 public:
  using Function = std::function<NodeStatus(TreeNode&)>;
  SimpleActionNode(NodeConfig config, Function fn)
      : SyncActionNode(std::move(config)), fn_(std::move(fn)) {}

 protected:
  NodeStatus onTick() override { return fn_(*this); }

 private:
  Function fn_;
};

class SimpleConditionNode final : public ConditionNode {
 public:
  using Function = std::function<NodeStatus(TreeNode&)>;
  SimpleConditionNode(NodeConfig config, Function fn)
      : ConditionNode(std::move(config)), fn_(std::move(fn)) {}

 protected:
  NodeStatus tick() override;

 private:
  Function fn_;
};

// ---- templates ----

template <class T>
Expected<T> TreeNode::getInput(std::string_view port_name) const {
  const PortBinding* b = port(port_name);
  std::string error;
  if (b && b->entry && b->info->direction != PortDirection::Output) {  // outputs: readPort refuses
    if (auto v = b->entry->get<T>(&error)) return std::move(*v);
    return Error{"port '" + std::string(port_name) + "' (" + b->text + "): " + error};
  }
  if (b && b->literal.has_value()) {
    if (const T* v = std::any_cast<T>(&b->literal)) return *v;
    if (auto v = convertAny<T>(b->literal, &error)) return std::move(*v);
    return Error{"port '" + std::string(port_name) + "': " + error};
  }
  auto any = readPort(port_name);  // produces the precise error
  if (!any) return Error{any.error()};
  return Error{"port '" + std::string(port_name) + "' has no value"};
}

template <class T>
Status TreeNode::setOutput(std::string_view port_name, T value) {
  std::string error;
  Entry* e = outputEntry(port_name, &error);
  if (!e) return Error{error};
  if (!e->set(std::move(value), &error)) {
    return Error{"output port '" + std::string(port_name) + "': " + error};
  }
  return {};
}

}  // namespace laserbt::bt
