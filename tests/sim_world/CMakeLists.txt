# Tests of laserbt::sim_world, the simulated world.
find_package(Threads REQUIRED)
function(laserbt_sim_world_test test_name)
  add_executable(sim_world_${test_name} ${test_name}.cpp)
  target_link_libraries(sim_world_${test_name} PRIVATE
    laserbt::build_options laserbt::sim_world GTest::gtest_main Threads::Threads)
  target_compile_definitions(sim_world_${test_name} PRIVATE
    LASERBT_SIM_WORLD_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
    LASERBT_REFERENCE_WORLD="${PROJECT_SOURCE_DIR}/trees/worlds/reference_world.xml")
  gtest_discover_tests(sim_world_${test_name} TEST_PREFIX "sim_world.")
endfunction()

laserbt_sim_world_test(world_file_test)
laserbt_sim_world_test(sim_arm_test)
laserbt_sim_world_test(sim_objects_test)
laserbt_sim_world_test(sim_gripper_test)
laserbt_sim_world_test(simulated_user_test)
laserbt_sim_world_test(sim_camera_test)
laserbt_sim_world_test(sim_world_test)
laserbt_sim_world_test(dwell_clips_test)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgcodecs)
target_link_libraries(sim_world_dwell_clips_test PRIVATE opencv_core opencv_imgcodecs)

# Not a test: `sim_world_bench [--rendered]` prints the cost of a 60 s scenario.
add_executable(sim_world_bench world_bench.cpp)
target_link_libraries(sim_world_bench PRIVATE laserbt::build_options laserbt::sim_world)
target_compile_definitions(sim_world_bench PRIVATE
  LASERBT_REFERENCE_WORLD="${PROJECT_SOURCE_DIR}/trees/worlds/reference_world.xml")
