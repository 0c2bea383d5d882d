# Domain side of the behaviour trees: what the laser-interface nodes use to drive devices.
# May depend on perception, motion and the driver interfaces (never on the simulator).
add_library(laserbt_laser_nodes
  trajectory_execution.cpp
)
add_library(laserbt::laser_nodes ALIAS laserbt_laser_nodes)
target_link_libraries(laserbt_laser_nodes
  PUBLIC laserbt::core laserbt::drivers laserbt::motion laserbt::bt
  PRIVATE laserbt::build_options)
