# motion: robot model (URDF), kinematics, IK, collision world, planner, trajectories,
# twist controller. Third-party headers (OMPL, FCL, OctoMap, urdfdom) stay in the .cpp files.
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(ompl REQUIRED)
find_package(fcl REQUIRED)
find_package(octomap REQUIRED)
find_package(urdfdom REQUIRED)
find_package(tinyxml2 REQUIRED)

add_library(laserbt_motion
  robot_model.cpp
  ik_solver.cpp
  collision_world.cpp
  fcl_collision_checker.cpp
  reference_scene.cpp
  trajectory.cpp
  planner.cpp
  twist_controller.cpp
  motion_config.cpp
)
add_library(laserbt::motion ALIAS laserbt_motion)
target_compile_definitions(laserbt_motion PRIVATE
  LASERBT_MOTION_MODELS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/models")
target_include_directories(laserbt_motion SYSTEM PRIVATE ${OMPL_INCLUDE_DIRS} ${OCTOMAP_INCLUDE_DIRS})
target_link_libraries(laserbt_motion
  PUBLIC laserbt::core Eigen3::Eigen
  PRIVATE laserbt::build_options ${OMPL_LIBRARIES} fcl ${OCTOMAP_LIBRARIES} urdfdom::urdfdom_model
          tinyxml2::tinyxml2)
