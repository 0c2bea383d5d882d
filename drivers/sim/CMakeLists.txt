# laserbt::sim -- the simulated RGB-D camera: scene of primitives, software renderer, textures,
# the reference table-top world and the labelled-dataset generator.
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs aruco)

add_library(laserbt_sim
  scene.cpp
  textures.cpp
  camera_renderer.cpp
  reference_scene.cpp
  dataset.cpp
)
add_library(laserbt::sim ALIAS laserbt_sim)
target_link_libraries(laserbt_sim
  PUBLIC laserbt::core Eigen3::Eigen
  PRIVATE laserbt::build_options opencv_core opencv_imgproc opencv_imgcodecs opencv_aruco
)
# The renderer's per-pixel loops gain about a third from -O3 (inlining and vectorisation of the
# blur and colour passes) over RelWithDebInfo's -O2; this keeps a 640x480 frame near 20 ms.
set_source_files_properties(camera_renderer.cpp PROPERTIES
  COMPILE_OPTIONS "$<$<CONFIG:RelWithDebInfo,Release>:-O3>")

add_subdirectory(world)
