# laserbt::daemon -- the runtime daemon behind `laserbt run`: config file, devices, the camera /
# tree / control loops, hot reload, faults, logs and the HTTP/JSON control API.
find_package(tinyxml2 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(Threads REQUIRED)
# Debian's cpp-httplib ships no CMake package: find the header.
find_path(LASERBT_HTTPLIB_INCLUDE_DIR httplib.h REQUIRED)

add_library(laserbt_daemon
  config.h
  config.cpp
  logger.h
  logger.cpp
  frame_processor.h
  devices.h
  devices.cpp
  daemon.h
  daemon.cpp
  control_server.h
  control_server.cpp
)
add_library(laserbt::daemon ALIAS laserbt_daemon)
target_include_directories(laserbt_daemon SYSTEM PRIVATE ${LASERBT_HTTPLIB_INCLUDE_DIR})
target_link_libraries(laserbt_daemon
  PUBLIC
    laserbt::core
    laserbt::bt
    laserbt::drivers
  PRIVATE
    laserbt::build_options
    tinyxml2::tinyxml2
    nlohmann_json::nlohmann_json
    Threads::Threads
)
