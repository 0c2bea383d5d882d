find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)

add_executable(laserbt
  main.cpp
  cmd_validate.cpp
  cmd_nodes.cpp
  cmd_exec.cpp
  cmd_bench.cpp
  cmd_render.cpp
  bench_tick.cpp
  registry.cpp
)
target_link_libraries(laserbt PRIVATE
  laserbt::build_options
  laserbt::bt
  laserbt::sim
  CLI11::CLI11
  nlohmann_json::nlohmann_json
)
target_compile_definitions(laserbt PRIVATE LASERBT_TREES_DIR="${PROJECT_SOURCE_DIR}/trees")
