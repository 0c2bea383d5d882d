# Tests of laserbt::sim_session: the daemon on the simulated world in lockstep.
find_package(nlohmann_json REQUIRED)
add_executable(sim_session_test sim_session_test.cpp)
target_link_libraries(sim_session_test PRIVATE
  laserbt::build_options laserbt::sim_session laserbt::motion nlohmann_json::nlohmann_json
  GTest::gtest_main)
target_compile_definitions(sim_session_test PRIVATE
  LASERBT_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
gtest_discover_tests(sim_session_test TEST_PREFIX "sim_session." DISCOVERY_TIMEOUT 30)
