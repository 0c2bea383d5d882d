#pragma once
// The node registry the command line and the daemon use: built-in nodes plus every domain node.

#include "bt_nodes/laser/robot_context.h"
#include "bt_nodes/node_registry.h"

namespace laserbt::apps {

/// A registry with every node a shipped tree may use. The laser nodes act on `context`; without
/// one (validation, the node model) they build but fail when ticked.
bt::NodeRegistry makeRegistry(laser::RobotContext* context = nullptr);

}  // namespace laserbt::apps
