# laserbt::drivers -- device interfaces (camera, arm, gripper, feedback) and data types, plugin
# loading of hardware drivers, record and replay. OpenCV (image I/O) and nlohmann-json stay
# private. The simulated world (drivers/sim) is its own target, added at the top level.
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgcodecs)
find_package(nlohmann_json REQUIRED)

add_library(laserbt_drivers
  types.h
  device_status.h
  camera.h
  arm.h
  gripper.h
  feedback.h
  plugin_abi.h
  plugin_params.h
  plugin_loader.h
  plugin_loader.cpp
  recording.h
  recording.cpp
  replay_camera.cpp
)
add_library(laserbt::drivers ALIAS laserbt_drivers)
target_link_libraries(laserbt_drivers
  PUBLIC
    laserbt::core
    Eigen3::Eigen
  PRIVATE
    laserbt::build_options
    opencv_core
    opencv_imgcodecs
    nlohmann_json::nlohmann_json
    ${CMAKE_DL_LIBS}
)

add_subdirectory(plugins/example)
