#pragma once
// An instantiated behaviour tree: owns its nodes and blackboards, ticks the root, and tells
// observers (loggers, monitors) about every status change.

#include <memory>
#include <string>
#include <vector>

#include "bt_nodes/blackboard.h"
#include "bt_nodes/tree_node.h"

namespace laserbt::bt {

/// Keeps an observer subscribed; unsubscribes when destroyed (safe after the tree is gone).
class Subscription {
 public:
  Subscription() = default;
  Subscription(std::weak_ptr<ObserverList> list, std::uint64_t id)
      : list_(std::move(list)), id_(id) {}
  Subscription(Subscription&&) noexcept = default;
  Subscription& operator=(Subscription&& other) noexcept;
  ~Subscription();
  void reset();

 private:
  std::weak_ptr<ObserverList> list_;
  std::uint64_t id_ = 0;
};

class Tree {
 public:
  Tree(std::unique_ptr<TreeNode> root, std::vector<Blackboard::Ptr> blackboards,
       std::string main_tree_id);
  Tree(Tree&&) noexcept;
  Tree& operator=(Tree&&) noexcept;
  ~Tree();

  /// Ticks the root once. A node that throws stops the whole tree (every running node is
  /// halted) and the NodeError, which names the node's path, propagates to the caller.
  NodeStatus tickOnce();
  /// Halts every running node (each exactly once) and resets the tree to IDLE.
  void haltTree();

  TreeNode& root() { return *root_; }
  NodeStatus status() const { return root_->status(); }
  /// The main tree's blackboard (the root scope).
  Blackboard& blackboard() { return *blackboards_.front(); }
  Blackboard::Ptr blackboardPtr() const { return blackboards_.front(); }
  const std::string& mainTreeId() const { return main_tree_id_; }
  /// Every node, parents before children.
  const std::vector<TreeNode*>& nodes() const { return nodes_; }
  /// nullptr when no node has that path.
  TreeNode* findNode(std::string_view path) const;

  /// Called on every status change of every node, on the ticking thread, until the returned
  /// Subscription is destroyed. Subscribe and unsubscribe while the tree is not being ticked.
  [[nodiscard]] Subscription addObserver(StatusObserver observer);

 private:
  std::unique_ptr<TreeNode> root_;
  std::vector<Blackboard::Ptr> blackboards_;
  std::string main_tree_id_;
  std::vector<TreeNode*> nodes_;
  std::shared_ptr<ObserverList> observers_;  // stable address for the nodes
};

}  // namespace laserbt::bt
