# The command line, run as a user runs it (the real binary, through a shell).
find_package(nlohmann_json REQUIRED)
add_executable(cli_test cli_test.cpp)
target_link_libraries(cli_test PRIVATE laserbt::build_options nlohmann_json::nlohmann_json GTest::gtest_main)
target_compile_definitions(cli_test PRIVATE LASERBT_BINARY="$<TARGET_FILE:laserbt>"
                                            LASERBT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(cli_test laserbt)
gtest_discover_tests(cli_test DISCOVERY_TIMEOUT 60)
