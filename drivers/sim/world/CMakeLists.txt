# laserbt::sim_world -- the simulated world: world files, the simulated arm, gripper, objects,
# user and camera, stepped together on a ManualClock (drivers/sim/world/README.md).
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(tinyxml2 REQUIRED)

add_library(laserbt_sim_world
  arm_geometry.h
  world_file.h
  world_file.cpp
  sim_arm.h
  sim_arm.cpp
  sim_objects.h
  sim_objects.cpp
  sim_gripper.h
  sim_gripper.cpp
  simulated_user.h
  simulated_user.cpp
  sim_camera.h
  sim_camera.cpp
  sim_world.h
  sim_world.cpp
  dwell_clips.h
  dwell_clips.cpp
)
add_library(laserbt::sim_world ALIAS laserbt_sim_world)
target_link_libraries(laserbt_sim_world
  PUBLIC laserbt::core laserbt::drivers laserbt::sim Eigen3::Eigen
  PRIVATE laserbt::build_options tinyxml2::tinyxml2
)
