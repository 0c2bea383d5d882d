# Tests of `laserbt demo` (apps/demo/) and the run-log plot tool (tools/plot_run.py).
find_package(OpenCV 4 REQUIRED COMPONENTS core imgcodecs)
find_package(nlohmann_json REQUIRED)

add_executable(demo_camera_strip_test camera_strip_test.cpp)
target_link_libraries(demo_camera_strip_test PRIVATE
  laserbt::build_options laserbt::demo laserbt::sim_world opencv_core opencv_imgcodecs
  GTest::gtest_main)
target_compile_definitions(demo_camera_strip_test PRIVATE
  LASERBT_REFERENCE_WORLD="${PROJECT_SOURCE_DIR}/trees/worlds/reference_world.xml")
gtest_discover_tests(demo_camera_strip_test TEST_PREFIX "demo.")

add_executable(demo_plot_run_test plot_run_test.cpp)
target_link_libraries(demo_plot_run_test PRIVATE
  laserbt::build_options opencv_core opencv_imgcodecs GTest::gtest_main)
target_compile_definitions(demo_plot_run_test PRIVATE
  LASERBT_PLOT_TOOL="${PROJECT_SOURCE_DIR}/tools/plot_run.py")
gtest_discover_tests(demo_plot_run_test TEST_PREFIX "demo.")

add_executable(demo_runner_test demo_runner_test.cpp)
target_link_libraries(demo_runner_test PRIVATE
  laserbt::build_options laserbt::demo nlohmann_json::nlohmann_json GTest::gtest_main)
target_compile_definitions(demo_runner_test PRIVATE
  LASERBT_DEMO_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
gtest_discover_tests(demo_runner_test TEST_PREFIX "demo.")

# `laserbt demo --out DIR` as a user runs it: the real binary, both tasks, every file.
add_executable(demo_command_test demo_command_test.cpp)
target_link_libraries(demo_command_test PRIVATE
  laserbt::build_options nlohmann_json::nlohmann_json GTest::gtest_main)
target_compile_definitions(demo_command_test PRIVATE LASERBT_BINARY="$<TARGET_FILE:laserbt>")
add_dependencies(demo_command_test laserbt)
gtest_discover_tests(demo_command_test TEST_PREFIX "demo.")
