# Compile settings shared by every laserbt target, carried by an interface target rather
# than global flags so that third-party code is compiled as its packagers intended.
add_library(laserbt_build_options INTERFACE)
add_library(laserbt::build_options ALIAS laserbt_build_options)
target_compile_options(laserbt_build_options INTERFACE -Wall -Wextra -Wpedantic)
target_include_directories(laserbt_build_options INTERFACE ${PROJECT_SOURCE_DIR})

if(LASERBT_SANITIZE)
  target_compile_options(laserbt_build_options INTERFACE
    -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  target_link_options(laserbt_build_options INTERFACE -fsanitize=address,undefined)
endif()

