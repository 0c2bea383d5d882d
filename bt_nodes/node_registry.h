#pragma once
// The node types a tree may use: their IDs, kinds, ports and how to build them. The XML loader,
// the validator and the editor schema all read this one registry.

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <type_traits>
#include <vector>

#include "bt_nodes/tree_node.h"

namespace laserbt::bt {

/// What a load-time node check sees of one XML element.
struct StaticNode {
  std::function<const std::string*(std::string_view port)>
      literal;  ///< a literal port value, or null
  int children = 0;
};

struct NodeManifest {
  std::string id;
  NodeKind kind = NodeKind::Action;
  PortsList ports;
  std::string description;
  int min_children = 0;
  int max_children = 0;  ///< -1: no upper bound
  /// Extra rule checked when the tree loads (e.g. counts against the number of children):
  /// returns an error text, or empty when the element is fine.
  std::function<std::string(const StaticNode&)> check = {};
  const PortInfo* findPort(std::string_view name) const;
};

using NodeBuilder = std::function<std::unique_ptr<TreeNode>(NodeConfig)>;

/// Child-count limits for registerNode; defaults follow the node kind.
struct ChildCount {
  int min = -2;  ///< -2: the kind's default
  int max = -2;
};

class NodeRegistry {
 public:
  /// An empty registry. Use registerBuiltinNodes() for the standard nodes.
  NodeRegistry() = default;

  /// Registers class T, which has a constructor T(NodeConfig) and `static PortsList
  /// providedPorts()`.
  template <class T>
  void registerNode(std::string id, std::string description = {}, ChildCount count = {});

  void registerSimpleAction(std::string id, SimpleActionNode::Function fn, PortsList ports = {},
                            std::string description = {});
  void registerSimpleCondition(std::string id, SimpleConditionNode::Function fn,
                               PortsList ports = {}, std::string description = {});
  /// Throws std::invalid_argument when the ID is taken or the manifest is inconsistent.
  void registerBuilder(NodeManifest manifest, NodeBuilder builder);

  /// nullptr when unknown.
  const NodeManifest* manifest(std::string_view id) const;
  /// Adds a load-time rule to a registered node. Throws std::invalid_argument when unknown.
  void setCheck(std::string_view id, std::function<std::string(const StaticNode&)> check);
  /// All manifests, sorted by ID.
  std::vector<const NodeManifest*> manifests() const;
  std::unique_ptr<TreeNode> create(std::string_view id, NodeConfig config) const;
  /// Registered IDs closest to `unknown` (edit distance), best first; empty when none is close.
  std::vector<std::string> suggest(std::string_view unknown, std::size_t max = 1) const;

 private:
  struct Registration {
    std::unique_ptr<NodeManifest> manifest;  // stable address: bindings point at its ports
    NodeBuilder builder;
  };
  std::map<std::string, Registration, std::less<>> nodes_;
};

/// The candidate closest to `word` by edit distance (case-insensitive), or "" when none is
/// close enough to be a likely typo.
std::string nearestName(std::string_view word, const std::vector<std::string>& candidates);

/// Adds the standard control, decorator and action nodes (BehaviorTree.CPP v4 names and ports).
void registerBuiltinNodes(NodeRegistry& registry);

template <class T>
void NodeRegistry::registerNode(std::string id, std::string description, ChildCount count) {
  NodeManifest m;
  m.id = id;
  if constexpr (std::is_base_of_v<SubTreeNode, T>) {
    m.kind = NodeKind::SubTree;
  } else if constexpr (std::is_base_of_v<ControlNode, T>) {
    m.kind = NodeKind::Control;
    m.min_children = 1;
    m.max_children = -1;
  } else if constexpr (std::is_base_of_v<DecoratorNode, T>) {
    m.kind = NodeKind::Decorator;
    m.min_children = m.max_children = 1;
  } else if constexpr (std::is_base_of_v<ConditionNode, T>) {
    m.kind = NodeKind::Condition;
  } else {
    static_assert(std::is_base_of_v<ActionNodeBase, T>, "T must derive from a node class");
    m.kind = NodeKind::Action;
  }
  if (count.min != -2) m.min_children = count.min;
  if (count.max != -2) m.max_children = count.max;
  m.ports = T::providedPorts();
  m.description = std::move(description);
  registerBuilder(std::move(m), [](NodeConfig config) -> std::unique_ptr<TreeNode> {
    return std::make_unique<T>(std::move(config));
  });
}

}  // namespace laserbt::bt
