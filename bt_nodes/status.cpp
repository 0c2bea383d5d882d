#include "bt_nodes/status.h"

namespace laserbt::bt {

std::string_view toString(NodeStatus status) {
  switch (status) {
    case NodeStatus::Idle:
      return "IDLE";
    case NodeStatus::Running:
      return "RUNNING";
    case NodeStatus::Success:
      return "SUCCESS";
    case NodeStatus::Failure:
      return "FAILURE";
    case NodeStatus::Skipped:
      return "SKIPPED";
  }
  return "?";
}

std::string_view toString(NodeKind kind) {
  switch (kind) {
    case NodeKind::Action:
      return "Action";
    case NodeKind::Condition:
      return "Condition";
    case NodeKind::Control:
      return "Control";
    case NodeKind::Decorator:
      return "Decorator";
    case NodeKind::SubTree:
      return "SubTree";
  }
  return "?";
}

std::optional<NodeStatus> parseNodeStatus(std::string_view text) {
  for (NodeStatus s : {NodeStatus::Idle, NodeStatus::Running, NodeStatus::Success,
                       NodeStatus::Failure, NodeStatus::Skipped}) {
    if (toString(s) == text) return s;
  }
  return std::nullopt;
}

}  // namespace laserbt::bt
