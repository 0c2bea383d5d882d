# laserbt::daemon -- the runtime daemon behind `laserbt run`: config file, devices, the camera /
# tree / control loops, hot reload, faults, logs and the HTTP/JSON control API.
find_package(tinyxml2 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(Threads REQUIRED)
# Debian's cpp-httplib (libcpp-httplib-dev) ships no CMake package but a compiled library and a
# pkg-config file whose -D flags change the classes' layout: use them, never the bare header.
find_package(PkgConfig REQUIRED)
pkg_check_modules(LASERBT_HTTPLIB REQUIRED IMPORTED_TARGET GLOBAL cpp-httplib)

add_library(laserbt_daemon
  config.h
  config.cpp
  logger.h
  logger.cpp
  frame_processor.h
  perception_processor.h
  perception_processor.cpp
  frame_recorder.h
  frame_recorder.cpp
  devices.h
  devices.cpp
  daemon.h
  daemon.cpp
  control_server.h
  control_server.cpp
)
add_library(laserbt::daemon ALIAS laserbt_daemon)
target_link_libraries(laserbt_daemon
  PUBLIC
    laserbt::core
    laserbt::bt
    laserbt::laser_nodes
    laserbt::motion
    laserbt::perception
    laserbt::drivers
  PRIVATE
    laserbt::build_options
    tinyxml2::tinyxml2
    nlohmann_json::nlohmann_json
    PkgConfig::LASERBT_HTTPLIB
    Threads::Threads
)
