#pragma once
// Geometric questions scenarios ask about the simulated world's objects.

#include <Eigen/Geometry>

#include "drivers/sim/world/sim_objects.h"

namespace laserbt::apps::scenario {

/// Centre of the object's top [m, base_link]: its origin's x and y, and the height of its
/// highest point (what a top grasp approaches and what "point at the bread" aims at).
Eigen::Vector3d objectTop(const drivers::sim::world::SimObjects& objects, int object);

struct InsideCheck {
  bool inside = false;
  Eigen::Vector3d p_Container{0, 0, 0};  ///< object origin in the container frame [m]
};
/// Whether the origin of `object` lies within the bounding box of the container's parts,
/// taken in the container frame (an open box or a glass: its walls and floor bound the inside).
InsideCheck insideCheck(const drivers::sim::world::SimObjects& objects, int object, int container);

}  // namespace laserbt::apps::scenario
