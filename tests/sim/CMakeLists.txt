# Tests of laserbt::sim, the simulated RGB-D camera.
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs aruco)

function(laserbt_sim_test test_name)
  add_executable(sim_${test_name} ${test_name}.cpp)
  target_link_libraries(sim_${test_name} PRIVATE
    laserbt::build_options laserbt::sim GTest::gtest_main
    opencv_core opencv_imgproc opencv_imgcodecs opencv_aruco)
  gtest_discover_tests(sim_${test_name} TEST_PREFIX "sim.")
endfunction()

laserbt_sim_test(scene_test)
laserbt_sim_test(camera_renderer_test)
laserbt_sim_test(textures_test)
laserbt_sim_test(dataset_test)
