#pragma once
// Plan-and-go: from the current joint state to a pointed target. IK gives goal configurations,
// the straight joint-space line is tried first, then an OMPL planner (RRTConnect by default,
// chosen by name) searches; the path is shortened and timed within the joint limits. A target
// that cannot be reached or is in collision is refused, with the reason, before anything moves.

#include <Eigen/Geometry>

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "core/clock.h"
#include "motion/collision_checker.h"
#include "motion/robot_model.h"
#include "motion/trajectory.h"

namespace laserbt::motion {

/// Where the tool should go. Frames: base_link, metres.
struct PlanTarget {
  enum class Kind {
    kTopGrasp,  ///< tool origin at X_BaseTool.translation(), tool z pointing down, yaw free
    kPose,      ///< the full pose X_BaseTool
  };
  Kind kind = Kind::kTopGrasp;
  Eigen::Isometry3d X_BaseTool = Eigen::Isometry3d::Identity();

  static PlanTarget topGrasp(const Eigen::Vector3d& p_BaseTool);
  static PlanTarget pose(const Eigen::Isometry3d& X_BaseTool);
};

enum class PlanStatus {
  kSuccess,
  kStartOutOfLimits,  ///< the current state violates the joint limits
  kStartInCollision,  ///< the current state is in collision (move out by jogging first)
  kGoalOutOfReach,    ///< no arm configuration reaches the target
  kGoalJointLimits,   ///< the target is reachable only beyond the joint limits
  kGoalInCollision,   ///< the target lies in an obstacle, or every way to reach it collides
  kNoPathFound,       ///< the planner gave up (time or collision-check budget, or cancelled)
};
const char* toString(PlanStatus status);

struct PlannerParams {
  /// OMPL geometric planner: RRTConnect, RRT, RRTstar, BiTRRT, PRM, KPIECE1, BKPIECE1,
  /// LBKPIECE1, EST, SBL.
  std::string planner = "RRTConnect";
  double timeout = 1.0;  ///< [s] on the Clock given to the planner (ignored without a clock)
  /// Hard budget of collision checks per query (deterministic stop, also without a clock).
  std::uint64_t max_collision_checks = 200000;
  /// [m] no robot surface point moves more than this between two checked states of a motion
  /// (bounded with RobotModel::jointReach()); 1 cm cannot step over a 2 cm obstacle.
  double motion_resolution = 0.01;
  bool try_direct_path = true;      ///< check the straight joint-space line before planning
  int max_goal_configurations = 4;  ///< IK solutions (nearest the start first) offered as goals
  double range = 0.0;               ///< [rad] planner step; 0: OMPL's default
  bool simplify = true;             ///< shortcut and drop redundant waypoints
  int shortcut_attempts = 100;      ///< random shortcut tries (0: OMPL's default)
  double velocity_scale = 1.0;      ///< fraction of the URDF velocity limits, (0, 1]
  double acceleration_scale = 1.0;  ///< fraction of the URDF acceleration limits, (0, 1]
  /// Baseline mode for benchmarks: OMPL's DiscreteMotionValidator with this fraction of the
  /// space extent as resolution and OMPL's own simplifySolution(); 0 = off (our validator).
  double ompl_default_segment_fraction = 0.0;
};

struct PlanResult {
  PlanStatus status = PlanStatus::kNoPathFound;
  std::string reason;             ///< human-readable; empty on success
  std::vector<JointVector> path;  ///< waypoints, start first [rad]
  Trajectory trajectory;          ///< timed path (empty unless success)
  bool direct = false;            ///< the straight line was valid, no search needed
  std::uint64_t collision_checks = 0;
};

/// Seeds OMPL's process-wide random generator. OMPL allows this only before its first random
/// number; later calls (with another seed) are ignored and return false.
bool seedPlanningRandomness(std::uint32_t seed);

class Planner {
 public:
  /// `clock` may be null: then only max_collision_checks bounds a query. Throws
  /// std::invalid_argument for an unknown planner name or bad parameters.
  Planner(const RobotModel& model, const CollisionChecker& checker, PlannerParams params = {},
          const Clock* clock = nullptr);
  ~Planner();
  Planner(const Planner&) = delete;
  Planner& operator=(const Planner&) = delete;

  /// Plans from `start` [rad] to the target. `cancel`, when set, is polled during the search
  /// and stops it (status kNoPathFound, reason "cancelled").
  PlanResult plan(const JointVector& start, const PlanTarget& target,
                  const std::function<bool()>& cancel = {}) const;
  /// Plans to a joint goal [rad].
  PlanResult planToJoints(const JointVector& start, const JointVector& goal,
                          const std::function<bool()>& cancel = {}) const;

  /// True when the straight motion a -> b is collision-free at motion_resolution.
  bool motionValid(const JointVector& a, const JointVector& b) const;

  static std::vector<std::string> plannerNames();
  const PlannerParams& params() const { return params_; }

 private:
  PlanResult search(const JointVector& start, const std::vector<JointVector>& goals,
                    const std::function<bool()>& cancel) const;
  PlanResult finish(PlanResult result) const;
  /// Fills `refused` and returns true when planning cannot start from `start`.
  bool startRefused(const JointVector& start, PlanResult& refused) const;

  const RobotModel& model_;
  const CollisionChecker& checker_;
  PlannerParams params_;
  const Clock* clock_;
  struct Ompl;
  std::unique_ptr<Ompl> ompl_;
};

}  // namespace laserbt::motion
