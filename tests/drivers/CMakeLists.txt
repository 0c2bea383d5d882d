# Tests of laserbt::drivers and of the example driver plugin (loaded through the plugin loader,
# as the daemon loads it). The broken plugins below exist only to test the loader's errors.
find_package(OpenCV 4 REQUIRED COMPONENTS core imgcodecs)

add_library(drivers_test_no_entry_plugin MODULE plugins/no_entry_plugin.cpp)
add_library(drivers_test_wrong_abi_plugin MODULE plugins/wrong_abi_plugin.cpp)
add_library(drivers_test_empty_plugin MODULE plugins/empty_plugin.cpp)
foreach(plugin drivers_test_no_entry_plugin drivers_test_wrong_abi_plugin drivers_test_empty_plugin)
  target_link_libraries(${plugin} PRIVATE laserbt::build_options laserbt::core)
endforeach()

function(laserbt_drivers_test test_name)
  add_executable(drivers_${test_name} ${test_name}.cpp)
  target_link_libraries(drivers_${test_name} PRIVATE
    laserbt::build_options laserbt::drivers GTest::gtest_main ${CMAKE_DL_LIBS} ${ARGN})
  target_compile_definitions(drivers_${test_name} PRIVATE
    LASERBT_EXAMPLE_PLUGIN="$<TARGET_FILE:laserbt_example_driver>"
    LASERBT_NO_ENTRY_PLUGIN="$<TARGET_FILE:drivers_test_no_entry_plugin>"
    LASERBT_WRONG_ABI_PLUGIN="$<TARGET_FILE:drivers_test_wrong_abi_plugin>"
    LASERBT_EMPTY_PLUGIN="$<TARGET_FILE:drivers_test_empty_plugin>")
  add_dependencies(drivers_${test_name} laserbt_example_driver drivers_test_no_entry_plugin
                   drivers_test_wrong_abi_plugin drivers_test_empty_plugin)
  gtest_discover_tests(drivers_${test_name} TEST_PREFIX "drivers.")
endfunction()

laserbt_drivers_test(plugin_loader_test)
laserbt_drivers_test(plugin_params_test)
laserbt_drivers_test(example_arm_test)
laserbt_drivers_test(example_camera_test)
# The pattern generator is checked directly as well, so compile it into the test.
target_sources(drivers_example_camera_test PRIVATE
  ${PROJECT_SOURCE_DIR}/drivers/plugins/example/example_camera.cpp)
laserbt_drivers_test(example_gripper_test)
laserbt_drivers_test(example_feedback_test)
laserbt_drivers_test(recording_test opencv_core opencv_imgcodecs)
laserbt_drivers_test(replay_camera_test)
