# Behaviour-tree engine suites. Each unit has its own executable so a failure names its unit.
set(LASERBT_BT_TEST_DATA ${CMAKE_CURRENT_SOURCE_DIR}/data)

function(laserbt_bt_test name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE laserbt::build_options laserbt::bt GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE LASERBT_BT_TEST_DATA="${LASERBT_BT_TEST_DATA}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS engine)
endfunction()

# The script language is a target of its own; its suite needs nothing else.
add_executable(bt_script_test script_test.cpp)
target_link_libraries(bt_script_test PRIVATE laserbt::build_options laserbt::bt_script GTest::gtest_main)
gtest_discover_tests(bt_script_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS engine)

# Engine suites, one per unit.
laserbt_bt_test(controls_test)
laserbt_bt_test(decorators_test)
laserbt_bt_test(leaves_test)
laserbt_bt_test(blackboard_test)
laserbt_bt_test(ports_test)
laserbt_bt_test(xml_loader_test)
laserbt_bt_test(validation_test)
laserbt_bt_test(include_test)
laserbt_bt_test(loggers_test)
laserbt_bt_test(node_model_test)
find_package(tinyxml2 REQUIRED)  # imported targets are visible only in the folder that finds them
target_link_libraries(node_model_test PRIVATE tinyxml2::tinyxml2)
