#include "bt_nodes/laser/laser_nodes.h"

namespace laserbt::laser {

void registerLaserNodes(bt::NodeRegistry& registry, RobotContext* context) {
  registerSpotNodes(registry, context);
  registerMotionNodes(registry, context);
}

}  // namespace laserbt::laser
