#pragma once
// The same scene as CollisionWorld, checked with FCL 0.7 directly: robot capsules and spheres,
// static boxes and the OctoMap octree as fcl::OcTree (Debian's FCL is built with octomap,
// FCL_HAVE_OCTOMAP = 1). No padding by default, no culling beyond FCL's own bounding volumes.
// This is the reference for the fast checker's tests and the "plain" planning baseline.

#include <memory>

#include "motion/collision_checker.h"
#include "motion/collision_world.h"

namespace octomap {
class OcTree;
}

namespace laserbt::motion {

struct FclCheckerParams {
  double robot_padding = 0.0;      ///< [m] added to every robot capsule radius (world checks)
  double gripper_position = -1.0;  ///< gripper joint position [m]; negative: its upper limit
  bool self_collision = true;      ///< check link pairs outside the allowed list
};

class FclCollisionChecker final : public CollisionChecker {
 public:
  explicit FclCollisionChecker(const RobotModel& model, FclCheckerParams params = {});
  ~FclCollisionChecker() override;
  FclCollisionChecker(const FclCollisionChecker&) = delete;
  FclCollisionChecker& operator=(const FclCollisionChecker&) = delete;

  /// Throws std::invalid_argument like CollisionWorld::addBox.
  void addBox(const CollisionBox& box);
  /// The octree is shared with FCL, which keeps a pointer to it.
  void setOccupancy(std::shared_ptr<const octomap::OcTree> tree);

  bool inCollision(const JointVector& q) const override;
  std::uint64_t checkCount() const override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace laserbt::motion
