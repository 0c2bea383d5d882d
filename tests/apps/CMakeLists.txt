# The command line, run as a user runs it (the real binary, through a shell).
find_package(nlohmann_json REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgcodecs)
add_executable(cli_test cli_test.cpp)
# The simulated camera draws the pictures `calibrate` is given; perception reads its output.
target_link_libraries(cli_test PRIVATE laserbt::build_options laserbt::sim laserbt::perception laserbt::drivers
                      ${OpenCV_LIBS} nlohmann_json::nlohmann_json GTest::gtest_main)
target_compile_definitions(cli_test PRIVATE LASERBT_BINARY="$<TARGET_FILE:laserbt>"
                                            LASERBT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(cli_test laserbt)
gtest_discover_tests(cli_test DISCOVERY_TIMEOUT 60)

# The clip judge of eval-detector (apps/eval_clips.cpp), on hand-made candidates and depth.
add_executable(eval_clips_test eval_clips_test.cpp ${PROJECT_SOURCE_DIR}/apps/eval_clips.cpp)
target_link_libraries(eval_clips_test PRIVATE laserbt::build_options laserbt::perception
                      nlohmann_json::nlohmann_json GTest::gtest_main)
gtest_discover_tests(eval_clips_test TEST_PREFIX "apps.")
