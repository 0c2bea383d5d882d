#include "apps/registry.h"

#include "bt_nodes/laser/laser_nodes.h"

namespace laserbt::apps {

bt::NodeRegistry makeRegistry(laser::RobotContext* context) {
  bt::NodeRegistry registry;
  bt::registerBuiltinNodes(registry);
  laser::registerLaserNodes(registry, context);
  return registry;
}

}  // namespace laserbt::apps
