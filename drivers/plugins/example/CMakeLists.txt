# The example driver plugin, loaded at run time by drivers/plugin_loader.h. It depends on the
# driver headers only (no laserbt library), as a lab's plugin would.
find_package(Eigen3 REQUIRED NO_MODULE)

add_library(laserbt_example_driver MODULE
  example_arm.cpp
  example_camera.cpp
  example_feedback.cpp
  example_gripper.cpp
  example_plugin.cpp
)
target_link_libraries(laserbt_example_driver PRIVATE laserbt::build_options laserbt::core
                                                     Eigen3::Eigen)
set_target_properties(laserbt_example_driver PROPERTIES
  PREFIX "lib"
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON
)
# GNU "unique" symbols (from inline statics in library headers) would pin the library in memory
# forever; without them the loader's dlclose() really unloads it, which its tests check.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  target_compile_options(laserbt_example_driver PRIVATE -fno-gnu-unique)
endif()
