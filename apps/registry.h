#pragma once
// The node registry the command line and the daemon use: built-in nodes plus every domain node.

#include "bt_nodes/node_registry.h"

namespace laserbt::apps {

/// A registry with every node a shipped tree may use.
bt::NodeRegistry makeRegistry();

}  // namespace laserbt::apps
