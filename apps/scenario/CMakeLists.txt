# laserbt::scenario -- tree-level scenario tests (trees/scenarios/README.md): the scenario file
# parser and validator, the runner on apps::sim::SimSession, JUnit output and the C++ fixture.
find_package(tinyxml2 REQUIRED)

add_library(laserbt_scenario
  scenario_file.h
  scenario_file.cpp
  world_queries.h
  world_queries.cpp
  tree_fixture.h
  tree_fixture.cpp
  scenario_runner.h
  scenario_runner.cpp
  junit.h
  junit.cpp
)
add_library(laserbt::scenario ALIAS laserbt_scenario)
target_link_libraries(laserbt_scenario
  PUBLIC
    laserbt::core
    laserbt::sim_session
    laserbt::sim_world
    laserbt::daemon
  PRIVATE
    laserbt::build_options
    laserbt::perception
    tinyxml2::tinyxml2
)
target_compile_definitions(laserbt_scenario PRIVATE
  LASERBT_SCENARIO_TREES_DIR="${PROJECT_SOURCE_DIR}/trees")
