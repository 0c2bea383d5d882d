#pragma once
// Registration of the standard nodes, split by family (see registerBuiltinNodes).

#include "bt_nodes/node_registry.h"

namespace laserbt::bt::builtin {

void registerControlNodes(NodeRegistry& registry);
void registerDecoratorNodes(NodeRegistry& registry);
void registerLeafNodes(NodeRegistry& registry);

}  // namespace laserbt::bt::builtin
