# The behaviour-tree scripting language: lexer, parser and evaluator. Standard library only.
add_library(laserbt_bt_script
  evaluator.cpp
  lexer.cpp
  number.cpp
  parser.cpp
  value.cpp
)
add_library(laserbt::bt_script ALIAS laserbt_bt_script)
target_include_directories(laserbt_bt_script PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(laserbt_bt_script PRIVATE laserbt::build_options)
