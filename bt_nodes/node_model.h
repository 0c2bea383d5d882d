#pragma once
// Editor schema generated from the registry: the Groot2 TreeNodesModel document and an XSD that
// XML editors use to check and complete tree files.

#include <string>

#include "bt_nodes/node_registry.h"

namespace laserbt::bt {

/// <root BTCPP_format="4"><TreeNodesModel>...</TreeNodesModel></root>, nodes sorted by ID,
/// ports with type, default and description.
std::string writeTreeNodesModel(const NodeRegistry& registry);

/// An XML Schema (XSD 1.0) for tree files that use the registry's nodes.
std::string writeTreeXsd(const NodeRegistry& registry);

}  // namespace laserbt::bt
