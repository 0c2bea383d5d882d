# laserbt::scenario: the scenario file parser, JUnit output, the C++ fixture, every shipped
# scenario (one test per file of trees/scenarios/), the caregiver guide's examples, and
# `laserbt test-tree` / `laserbt validate` through the real binary.
function(laserbt_scenario_test name)
  add_executable(scenario_${name} ${name}.cpp)
  target_link_libraries(scenario_${name} PRIVATE
    laserbt::build_options laserbt::scenario laserbt::registry laserbt::bt GTest::gtest_main)
  target_compile_definitions(scenario_${name} PRIVATE
    LASERBT_TREES_DIR="${PROJECT_SOURCE_DIR}/trees")
  gtest_discover_tests(scenario_${name} TEST_PREFIX "scenario." DISCOVERY_TIMEOUT 60)
endfunction()

laserbt_scenario_test(scenario_file_test)
laserbt_scenario_test(junit_test)
laserbt_scenario_test(tree_fixture_test)
laserbt_scenario_test(scenario_suite_test)
laserbt_scenario_test(readme_examples_test)

if(TARGET laserbt)
  laserbt_scenario_test(test_tree_command_test)
  target_compile_definitions(scenario_test_tree_command_test PRIVATE
    LASERBT_BINARY="$<TARGET_FILE:laserbt>")
  add_dependencies(scenario_test_tree_command_test laserbt)
endif()
