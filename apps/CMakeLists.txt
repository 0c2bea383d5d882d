add_subdirectory(daemon)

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
  cmd_eval_detector.cpp
  cmd_calibrate.cpp
  cmd_run.cpp
  registry.cpp
)
target_link_libraries(laserbt PRIVATE
  laserbt::build_options
  laserbt::bt
  laserbt::motion
  laserbt::sim
  laserbt::perception
  laserbt::daemon
  opencv_core
  opencv_imgcodecs
  CLI11::CLI11
  nlohmann_json::nlohmann_json
)
target_compile_definitions(laserbt PRIVATE LASERBT_TREES_DIR="${PROJECT_SOURCE_DIR}/trees")
