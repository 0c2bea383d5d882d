#pragma once
// Node statuses and kinds of the behaviour-tree engine (BehaviorTree.CPP v4 semantics).

#include <optional>
#include <string_view>

namespace laserbt::bt {

enum class NodeStatus { Idle, Running, Success, Failure, Skipped };

enum class NodeKind { Action, Condition, Control, Decorator, SubTree };

/// "IDLE", "RUNNING", "SUCCESS", "FAILURE", "SKIPPED".
std::string_view toString(NodeStatus status);
/// "Action", "Condition", "Control", "Decorator", "SubTree" (the XML element names).
std::string_view toString(NodeKind kind);
/// Parses the names above (case-sensitive, upper case for statuses).
std::optional<NodeStatus> parseNodeStatus(std::string_view text);

inline bool isCompleted(NodeStatus s) {
  return s == NodeStatus::Success || s == NodeStatus::Failure;
}

}  // namespace laserbt::bt
