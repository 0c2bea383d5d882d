#pragma once
// Inverse kinematics of the arm's tool frame: a full pose, or the paper's top grasp (a position
// with the tool z axis pointing down, yaw free). Closed form for arms with a spherical wrist
// (all eight branches, polished by Newton steps), damped least squares from several seeds
// otherwise. Frames: targets are X_BaseTool / p_BaseTool in `base_link`, metres and radians.

#include <Eigen/Geometry>

#include <cstdint>
#include <functional>
#include <random>
#include <vector>

#include "motion/robot_model.h"

namespace laserbt::motion {

/// Why IK found no usable configuration, in the order the checks are made.
enum class IkStatus {
  kSuccess,      ///< at least one solution within limits that the validity check accepts
  kOutOfReach,   ///< no configuration reaches the target at all (ignoring limits)
  kJointLimits,  ///< the target is reachable only outside the joint limits
  kCollision,    ///< every solution within limits is rejected by the validity check
};
const char* toString(IkStatus status);

struct IkOptions {
  double position_tolerance = 1e-6;     ///< [m] accepted tool position error
  double orientation_tolerance = 1e-6;  ///< [rad] accepted tool orientation error
  int max_iterations = 60;              ///< Newton / DLS iterations per seed
  int random_seeds = 12;  ///< extra random seeds when there is no closed form (needs an rng)
  /// Top grasp: besides the q6 nearest the seed, also try q6 + k * this [rad] (k = +-1, +-2)
  /// so that a collision-free gripper yaw can be found.
  double top_grasp_yaw_step = 1.5707963267948966;
};

/// Accepts or rejects a candidate configuration (e.g. a collision check). Empty: accept all.
using ConfigurationFilter = std::function<bool(const JointVector&)>;

class IkSolver {
 public:
  explicit IkSolver(const RobotModel& model, IkOptions options = {});

  /// Solutions for a full tool pose, within limits and accepted by `filter`, sorted by
  /// distance to `seed` (nearest first; duplicates removed). `rng` seeds the numeric fallback
  /// (may be null for arms with a closed form). Returns why none was found.
  IkStatus solve(const Eigen::Isometry3d& X_BaseTool, const JointVector& seed,
                 std::vector<JointVector>& solutions, const ConfigurationFilter& filter = {},
                 std::mt19937_64* rng = nullptr) const;

  /// Top grasp: tool origin at p_BaseTool with the tool z axis along -z of the base; the yaw
  /// about that axis is free (chosen near the seed's).
  IkStatus solveTopGrasp(const Eigen::Vector3d& p_BaseTool, const JointVector& seed,
                         std::vector<JointVector>& solutions,
                         const ConfigurationFilter& filter = {},
                         std::mt19937_64* rng = nullptr) const;

  /// Newton polish of q towards the pose (no limits); true when within tolerance.
  bool refine(const Eigen::Isometry3d& X_BaseTool, JointVector& q) const;

  const RobotModel& model() const { return model_; }

 private:
  /// Closed-form branches (up to 8), unwrapped near the seed; empty when unreachable.
  void analyticBranches(const Eigen::Isometry3d& X_BaseTool, const JointVector& seed,
                        std::vector<JointVector>& out) const;
  bool refineTopGrasp(const Eigen::Vector3d& p_BaseTool, JointVector& q) const;
  IkStatus finish(std::vector<JointVector>& raw, const JointVector& seed,
                  std::vector<JointVector>& solutions, const ConfigurationFilter& filter) const;

  const RobotModel& model_;
  IkOptions options_;
};

/// Tool orientation of a top grasp with the given yaw [rad] about base z: tool z = -z_Base,
/// tool x = (cos yaw, sin yaw, 0).
Eigen::Matrix3d topGraspRotation(double yaw);

}  // namespace laserbt::motion
