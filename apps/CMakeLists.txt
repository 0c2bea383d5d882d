add_subdirectory(daemon)

# Every node a shipped tree may use (apps/registry.h).
add_library(laserbt_registry registry.cpp)
add_library(laserbt::registry ALIAS laserbt_registry)
target_link_libraries(laserbt_registry
  PUBLIC laserbt::bt laserbt::laser_nodes
  PRIVATE laserbt::build_options)

add_subdirectory(sim)
add_subdirectory(scenario)
add_subdirectory(demo)

find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgcodecs)

add_executable(laserbt
  main.cpp
  cmd_validate.cpp
  cmd_nodes.cpp
  cmd_exec.cpp
  cmd_bench.cpp
  cmd_render.cpp
  bench_tick.cpp
  bench_planning.cpp
  bench_twist.cpp
  bench_perception.cpp
  bench_detectors.cpp
  bench_daemon.cpp
  cmd_eval_detector.cpp
  eval_clips.cpp
  cmd_calibrate.cpp
  cmd_run.cpp
  cmd_demo.cpp
  cmd_test_tree.cpp
)
target_link_libraries(laserbt PRIVATE
  laserbt::build_options
  laserbt::bt
  laserbt::motion
  laserbt::sim
  laserbt::sim_world
  laserbt::perception
  laserbt::daemon
  laserbt::demo
  laserbt::registry
  laserbt::sim_session
  laserbt::scenario
  opencv_core
  opencv_imgcodecs
  CLI11::CLI11
  nlohmann_json::nlohmann_json
)
target_compile_definitions(laserbt PRIVATE LASERBT_TREES_DIR="${PROJECT_SOURCE_DIR}/trees")
