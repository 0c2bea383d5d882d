#pragma once
// The reference world with the fake gantry (fake_gantry.h) for the world-level tests.

#include <chrono>

#include "drivers/sim/world/sim_world.h"
#include "drivers/sim/world/world_file.h"
#include "fake_gantry.h"

namespace laserbt::drivers::sim::world::testing {

/// Gantry parked out of the way, at the robot's side of the table (x = 0.05, z = 0.5).
inline SimWorldParams gantryWorldParams(std::uint64_t seed = 1) {
  SimWorldParams p;
  p.seed = seed;
  p.arm = gantryParams({0.05, 0.0, 0.5, 0.0, 0.0, 0.0});
  return p;
}

/// The reference world; `small_camera` shrinks the image to 160x120 for fast rendering.
inline WorldDescription referenceWorld(bool small_camera = false) {
  WorldDescription w = loadWorldFile(LASERBT_REFERENCE_WORLD);
  if (small_camera) {
    w.camera.intrinsics = {160, 120, 153.75, 153.75, 80.0, 60.0};
  }
  return w;
}

inline void run(SimWorld& world, Duration d, Duration dt = std::chrono::milliseconds(10)) {
  const Timestamp end = world.clock().now() + d;
  while (world.clock().now() < end) world.step(dt);
}

}  // namespace laserbt::drivers::sim::world::testing
