find_package(GTest REQUIRED)
include(GoogleTest)

add_subdirectory(bt_nodes)
add_subdirectory(sim)
add_subdirectory(perception)
add_subdirectory(fuzz)
add_subdirectory(apps)
