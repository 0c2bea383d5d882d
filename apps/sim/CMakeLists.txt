# laserbt::sim_session -- the daemon on the simulated world in lockstep on simulated time
# (apps/sim/sim_session.h): `laserbt run` without a config, `demo`, `test-tree`, the fixtures.
add_library(laserbt_sim_session
  sim_session.h
  sim_session.cpp
)
add_library(laserbt::sim_session ALIAS laserbt_sim_session)
target_link_libraries(laserbt_sim_session
  PUBLIC laserbt::daemon laserbt::sim_world
  PRIVATE laserbt::build_options laserbt::registry laserbt::perception laserbt::motion)
target_compile_definitions(laserbt_sim_session PRIVATE
  LASERBT_TREES_DIR="${PROJECT_SOURCE_DIR}/trees")
