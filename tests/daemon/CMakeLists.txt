# Tests of laserbt::daemon (the runtime daemon) on the example driver plugin, and of
# `laserbt run` through the real binary.
find_package(nlohmann_json REQUIRED)
if(NOT TARGET PkgConfig::LASERBT_HTTPLIB)  # made GLOBAL by apps/daemon
  message(FATAL_ERROR "tests/daemon needs apps/daemon (PkgConfig::LASERBT_HTTPLIB)")
endif()

function(laserbt_daemon_test test_name)
  add_executable(daemon_${test_name} ${test_name}.cpp)
  target_link_libraries(daemon_${test_name} PRIVATE
    laserbt::build_options laserbt::daemon nlohmann_json::nlohmann_json PkgConfig::LASERBT_HTTPLIB
    GTest::gtest_main)
  target_compile_definitions(daemon_${test_name} PRIVATE
    LASERBT_EXAMPLE_PLUGIN="$<TARGET_FILE:laserbt_example_driver>"
    LASERBT_TREES_DIR="${PROJECT_SOURCE_DIR}/trees")
  add_dependencies(daemon_${test_name} laserbt_example_driver)
  gtest_discover_tests(daemon_${test_name} TEST_PREFIX "daemon." DISCOVERY_TIMEOUT 30)
endfunction()

laserbt_daemon_test(config_test)
laserbt_daemon_test(logger_test)
laserbt_daemon_test(daemon_test)
laserbt_daemon_test(control_server_test)
laserbt_daemon_test(perception_processor_test)
laserbt_daemon_test(frame_recorder_test)
if(TARGET laserbt)  # absent in partial builds (e.g. a sanitizer build of the daemon alone)
  laserbt_daemon_test(run_command_test)
  target_compile_definitions(daemon_run_command_test PRIVATE
    LASERBT_BINARY="$<TARGET_FILE:laserbt>")
  add_dependencies(daemon_run_command_test laserbt)
endif()
