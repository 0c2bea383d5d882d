# laserbt::demo -- `laserbt demo`: the bread and bottle tasks end to end on the simulated world
# through the scenario runner, their run logs and plots (tools/plot_run.py), and a strip of
# camera frames with the detected spot drawn.
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(nlohmann_json REQUIRED)

add_library(laserbt_demo
  camera_strip.h
  camera_strip.cpp
  demo_runner.h
  demo_runner.cpp
)
add_library(laserbt::demo ALIAS laserbt_demo)
target_link_libraries(laserbt_demo
  PUBLIC
    laserbt::core
    laserbt::sim
  PRIVATE
    laserbt::build_options
    laserbt::daemon
    laserbt::scenario
    laserbt::sim_world
    laserbt::perception
    opencv_core
    opencv_imgproc
    opencv_imgcodecs
    nlohmann_json::nlohmann_json
)
target_compile_definitions(laserbt_demo PRIVATE
  LASERBT_PLOT_TOOL="${PROJECT_SOURCE_DIR}/tools/plot_run.py")
