# Domain side of the behaviour trees: the laser-interface nodes and what they use to drive
# devices. May depend on perception, motion and the driver interfaces (never on the simulator).
add_library(laserbt_laser_nodes
  robot_context.h
  laser_nodes.h
  laser_nodes.cpp
  node_support.h
  node_support.cpp
  spot_nodes.cpp
  button_nodes.cpp
  gripper_nodes.cpp
  motion_nodes.cpp
  trajectory_execution.cpp
)
add_library(laserbt::laser_nodes ALIAS laserbt_laser_nodes)
target_link_libraries(laserbt_laser_nodes
  PUBLIC laserbt::core laserbt::drivers laserbt::motion laserbt::perception laserbt::bt
  PRIVATE laserbt::build_options)
