#pragma once
// What the planner needs from a collision model: a yes/no per arm configuration. Implemented by
// CollisionWorld (our own capsule-vs-box checker, the fast path) and FclCollisionChecker (FCL,
// the reference and the "plain" baseline of the planning benchmark).

#include <Eigen/Core>

#include <cstdint>
#include <string>

#include "motion/robot_model.h"

namespace laserbt::motion {

class CollisionChecker {
 public:
  virtual ~CollisionChecker() = default;
  /// True when the arm at q [rad] touches an obstacle or itself (allowed pairs excepted).
  /// Not thread-safe: implementations keep scratch buffers; use one checker per thread.
  virtual bool inCollision(const JointVector& q) const = 0;
  /// Number of inCollision() calls so far (for benchmarks).
  virtual std::uint64_t checkCount() const = 0;
  /// For refusal messages: "<link> touches <obstacle>", or empty when q is free or the
  /// checker cannot tell.
  virtual std::string describeCollision(const JointVector& q) const {
    (void)q;
    return {};
  }
  /// True when the point p_Base [m] lies inside an obstacle; false when unknown.
  virtual bool pointInObstacle(const Eigen::Vector3d& p_Base) const {
    (void)p_Base;
    return false;
  }
};

}  // namespace laserbt::motion
