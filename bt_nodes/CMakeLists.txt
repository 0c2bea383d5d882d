# The behaviour-tree engine: nodes, ports, blackboard, XML loader and validator, built-in nodes,
# loggers and the editor schema. Depends on tinyxml2 and the standard library only.
find_package(tinyxml2 REQUIRED)

add_subdirectory(script)

add_library(laserbt_bt
  status.cpp
  types.cpp
  ports.cpp
  blackboard.cpp
  tree_node.cpp
  tree.cpp
  node_registry.cpp
  script_environment.cpp
  builtin/controls.cpp
  builtin/decorators.cpp
  builtin/leaves.cpp
  xml_parse.cpp
  xml_validate.cpp
  xml_build.cpp
  xml_loader.cpp
  loggers.cpp
  node_model.cpp
)
add_library(laserbt::bt ALIAS laserbt_bt)
target_include_directories(laserbt_bt PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(laserbt_bt
  PUBLIC laserbt::core laserbt::bt_script
  PRIVATE laserbt::build_options tinyxml2::tinyxml2)

add_subdirectory(laser)
