#pragma once
// The laser-interface nodes: conditions on the spot, the keyboard and the gripper; actions that
// move the arm, jog it, grip and give feedback; the OnButton decorator (hold / toggle / step).
// Their ports, defaults and descriptions are in the node model (editor_schema/).

#include "bt_nodes/laser/robot_context.h"
#include "bt_nodes/node_registry.h"

namespace laserbt::laser {

/// Registers every laser node. `context` must outlive the trees built from the registry; it
/// may be null for tools that only validate or describe trees (`laserbt validate`, `nodes`):
/// such nodes build, and fail with a NodeError naming their path when ticked.
void registerLaserNodes(bt::NodeRegistry& registry, RobotContext* context);

/// The two halves, for tests: spot, keyboard, gripper and feedback nodes and OnButton
/// (spot_nodes.cpp, button_nodes.cpp, gripper_nodes.cpp) ...
void registerSpotNodes(bt::NodeRegistry& registry, RobotContext* context);
/// ... and the arm motion nodes (motion_nodes.cpp).
void registerMotionNodes(bt::NodeRegistry& registry, RobotContext* context);

}  // namespace laserbt::laser
