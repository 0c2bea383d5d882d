#pragma once
// The robot's shape as the simulated world needs it: where the tool is and which capsules the
// links occupy, for a joint configuration. The world knows no kinematics (DESIGN.md: drivers
// know no planner); the daemon injects a function built from motion's RobotModel, tests
// inject a fake chain of their own.

#include <Eigen/Geometry>

#include <functional>
#include <string>
#include <vector>

namespace laserbt::drivers::sim::world {

/// One link as a capsule: a segment of `length` along the z axis of X_BaseLink, centred on
/// its origin, swept by a sphere of `radius`.
struct LinkCapsule {
  std::string name;
  Eigen::Isometry3d X_BaseLink = Eigen::Isometry3d::Identity();  ///< capsule frame, base_link
  double radius = 0.04;                                          ///< [m]
  double length = 0.1;                                           ///< segment length [m], >= 0
};

/// Pose of the tool frame (between the gripper tips, z out of the gripper, jaws closing
/// along tool y) and the link capsules, all in base_link [m].
struct ArmGeometry {
  Eigen::Isometry3d X_BaseTool = Eigen::Isometry3d::Identity();
  std::vector<LinkCapsule> links;
};

/// Fills `out` for the joint positions `q` (model joint order, [rad or m]). Called once per
/// world step; it should reuse `out.links`' storage. Must not throw for q within limits.
using ArmGeometryFn = std::function<void(const std::vector<double>& q, ArmGeometry& out)>;

}  // namespace laserbt::drivers::sim::world
