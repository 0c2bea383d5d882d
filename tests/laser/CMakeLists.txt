add_executable(laser_trajectory_execution_test trajectory_execution_test.cpp)
target_link_libraries(laser_trajectory_execution_test PRIVATE laserbt::build_options laserbt::laser_nodes GTest::gtest_main)
gtest_discover_tests(laser_trajectory_execution_test DISCOVERY_TIMEOUT 60)

# Shared test context of the laser-node tests (author N2): the reference arm simulated on a
# ManualClock behind the RobotContext interface.
add_library(laserbt_laser_test_context STATIC test_robot_context.h test_robot_context.cpp)
target_link_libraries(laserbt_laser_test_context
  PUBLIC laserbt::laser_nodes laserbt::sim_world laserbt::motion laserbt::perception
  PRIVATE laserbt::build_options)
target_compile_definitions(laserbt_laser_test_context
  PRIVATE LASERBT_PAPER_KEYBOARD="${PROJECT_SOURCE_DIR}/trees/keyboards/paper_keyboard.xml")

# Spot, button and gripper nodes (author N1).
foreach(unit spot_nodes button_nodes gripper_nodes)
  add_executable(laser_${unit}_test ${unit}_test.cpp)
  target_link_libraries(laser_${unit}_test
    PRIVATE laserbt::build_options laserbt_laser_test_context laserbt::laser_nodes GTest::gtest_main)
  gtest_discover_tests(laser_${unit}_test DISCOVERY_TIMEOUT 60)
endforeach()

add_executable(laser_motion_nodes_test motion_nodes_test.cpp)
target_link_libraries(laser_motion_nodes_test
  PRIVATE laserbt::build_options laserbt_laser_test_context GTest::gtest_main)
gtest_discover_tests(laser_motion_nodes_test DISCOVERY_TIMEOUT 60)

add_executable(laser_test_robot_context_test test_robot_context_test.cpp)
target_link_libraries(laser_test_robot_context_test
  PRIVATE laserbt::build_options laserbt_laser_test_context GTest::gtest_main)
gtest_discover_tests(laser_test_robot_context_test DISCOVERY_TIMEOUT 60)
