#pragma once
// The reference set-up of DESIGN.md ("The reference set-up") as motion-layer objects, for the
// default simulated world, the tests and the benchmarks. Base frame, metres.

#include <vector>

#include "motion/collision_world.h"
#include "motion/robot_model.h"

namespace laserbt::motion {

struct ReferenceSceneParams {
  double table_thickness = 0.04;  ///< [m] the table top spans z = -thickness .. 0
  bool include_user = true;       ///< the user's bounding box at the far edge
};

/// The table (x 0..0.8, y -0.6..0.6, top at z = 0; `base_link` stands on it and is ignored) and
/// the user's box (x 0.95..1.4, y -0.3..0.3, z 0..0.9).
std::vector<CollisionBox> referenceSceneBoxes(const ReferenceSceneParams& params = {});

/// Workspace of pointed targets (tool tip), from DESIGN.md: x 0.15..0.75, y -0.35..0.35,
/// z 0..0.4 [m].
Eigen::AlignedBox3d referenceWorkspace();

/// A ready pose of the reference arm: tool 0.3 m above the table middle (0.4, 0, 0.3), pointing
/// down, elbow up. Throws std::runtime_error if `model` cannot reach it.
JointVector referenceHomeConfiguration(const RobotModel& model);

}  // namespace laserbt::motion
