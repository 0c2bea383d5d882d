# Header-only leaf shared by all modules: the clock interface and time types.
add_library(laserbt_core INTERFACE)
add_library(laserbt::core ALIAS laserbt_core)
target_include_directories(laserbt_core INTERFACE ${PROJECT_SOURCE_DIR})
