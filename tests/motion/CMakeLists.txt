find_package(GTest REQUIRED)
include(GoogleTest)

# One executable per unit of the motion module.
foreach(unit robot_model ik_solver collision_world fcl_collision_checker trajectory planner twist_controller
             motion_config)
  add_executable(motion_${unit}_test ${unit}_test.cpp)
  target_link_libraries(motion_${unit}_test PRIVATE laserbt::build_options laserbt::motion
                        GTest::gtest_main)
  gtest_discover_tests(motion_${unit}_test TEST_PREFIX "motion." DISCOVERY_TIMEOUT 30)
endforeach()
target_compile_definitions(motion_motion_config_test PRIVATE
  LASERBT_MOTION_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
