#pragma once
// The arm's surroundings for collision checks: static boxes (table, user, keyboard area), the
// occupancy map from perception as padded voxel boxes, and the arm itself (capsules from the
// URDF, self-collision outside the allowed pairs). All in the `base_link` frame, metres.
//
// Why not FCL in the hot loop: FCL gives an octree an unbounded box, so its broad phase never
// culls it, and its distance queries against octrees cost milliseconds. Here voxels live in a
// uniform grid, each robot capsule only looks at the cells its bounding box overlaps, and the
// exact capsule-vs-box test runs only on those: a full-arm check costs about a microsecond.
// FclCollisionChecker checks the same scene with FCL and is used to cross-validate this one.

#include <Eigen/Geometry>

#include <cstdint>
#include <string>
#include <vector>

#include "motion/collision_checker.h"
#include "motion/robot_model.h"

namespace octomap {
class OcTree;
}

namespace laserbt::motion {

/// A static obstacle: an oriented box.
struct CollisionBox {
  std::string name;
  Eigen::Isometry3d X_BaseBox = Eigen::Isometry3d::Identity();  ///< box centre and axes
  Eigen::Vector3d size = Eigen::Vector3d::Zero();               ///< full edge lengths [m]
  /// Robot links this box never collides with (e.g. the table and `base_link` it stands on).
  std::vector<std::string> ignored_links;
};

struct CollisionWorldParams {
  double robot_padding = 0.005;  ///< [m] added to every robot capsule radius (not self checks)
  double box_padding = 0.0;      ///< [m] added to every static box half-size
  double octree_padding = 0.01;  ///< [m] added to every occupied voxel half-size
  double grid_cell_size = 0.08;  ///< [m] cell edge of the voxel grid
  /// Gripper joint position assumed for checks [m]; negative: its upper limit (widest open,
  /// the safest assumption while the gripper moves).
  double gripper_position = -1.0;
  bool self_collision = true;  ///< check link pairs outside the allowed list
};

/// Nearest pair found by CollisionWorld::distance().
struct DistanceResult {
  double distance = 0.0;  ///< [m] between padded surfaces; <= 0 in contact
  int robot_link = -1;    ///< link of the robot point
  Eigen::Vector3d robot_point = Eigen::Vector3d::Zero();  ///< nearest point on that link [m]
  /// -1: a world obstacle; otherwise the other robot link (self distance).
  int other_link = -1;
  Eigen::Vector3d other_point = Eigen::Vector3d::Zero();  ///< nearest point on the other side
};

/// Which shapes a configuration hits (for refusal messages).
struct CollisionReport {
  bool collision = false;
  std::string robot_link;  ///< first colliding link
  std::string obstacle;    ///< box name, "occupancy map", or the other link's name
};

/// Not thread-safe (scratch buffers): give the planner and the twist controller loop their own
/// copies (the class is copyable; copies share only the RobotModel, which must outlive them).
class CollisionWorld final : public CollisionChecker {
 public:
  /// Throws std::invalid_argument on negative padding or a non-positive cell size.
  explicit CollisionWorld(const RobotModel& model, CollisionWorldParams params = {});

  /// Throws std::invalid_argument for a box with a non-positive size or an unknown ignored link.
  void addBox(const CollisionBox& box);
  void clearBoxes();
  const std::vector<CollisionBox>& boxes() const { return boxes_; }

  /// Replaces the occupancy: every occupied leaf of `tree` (in the base frame) becomes an
  /// axis-aligned voxel box, padded by octree_padding.
  void setOccupancy(const octomap::OcTree& tree);
  /// Same from voxel boxes already in the base frame (unpadded; padding is added here).
  void setOccupiedVoxels(const std::vector<Eigen::AlignedBox3d>& voxels);
  std::size_t voxelCount() const { return voxels_.size(); }

  bool inCollision(const JointVector& q) const override;
  std::uint64_t checkCount() const override { return checks_; }
  CollisionReport check(const JointVector& q) const;

  /// Smallest distance [m] between the padded robot and the world (boxes, voxels) and, when
  /// self_collision is on, between non-allowed link pairs; at most `max_distance` (obstacles
  /// farther away are not looked at, and max_distance is returned when nothing is nearer).
  double distance(const JointVector& q, double max_distance,
                  DistanceResult* nearest = nullptr) const;

  /// True when p_Base [m] is inside a (padded) box or voxel.
  bool pointInObstacle(const Eigen::Vector3d& p_Base) const override;
  std::string describeCollision(const JointVector& q) const override;

  const RobotModel& model() const { return model_; }
  const CollisionWorldParams& params() const { return params_; }

 private:
  struct Segment {
    Eigen::Vector3d a, b;
    double radius;
    int link;
    Eigen::AlignedBox3d bounds;
  };
  struct BoxShape {
    Eigen::Isometry3d X_BoxBase;  ///< inverse pose
    Eigen::Vector3d half;         ///< padded half size
    Eigen::AlignedBox3d bounds;   ///< in the base frame
    std::vector<char> ignores;    ///< per link
  };
  void placeCapsules(const JointVector& q) const;
  void buildGrid();
  bool firstHit(CollisionReport* report) const;

  const RobotModel& model_;
  CollisionWorldParams params_;
  std::vector<CollisionBox> boxes_;
  std::vector<BoxShape> box_shapes_;
  std::vector<Eigen::AlignedBox3d> voxels_;  ///< padded
  // Voxel grid, compressed rows: voxels of cell c are grid_items_[grid_start_[c] .. [c+1]).
  Eigen::Vector3d grid_origin_ = Eigen::Vector3d::Zero();
  Eigen::Vector3i grid_dims_ = Eigen::Vector3i::Zero();
  std::vector<std::uint32_t> grid_start_;
  std::vector<std::uint32_t> grid_items_;
  std::vector<std::pair<int, int>> self_pairs_;  ///< capsule index pairs to check
  // Scratch (hence not thread-safe).
  mutable std::vector<Eigen::Isometry3d> poses_;
  mutable std::vector<Segment> segments_;
  mutable std::uint64_t checks_ = 0;
};

/// Distance [m] from segment a..b to an axis-aligned box [lo, hi]; `t` gets the segment
/// parameter of the nearest point (0 at a, 1 at b). Exact up to 1e-9 m.
double segmentBoxDistance(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                          const Eigen::Vector3d& lo, const Eigen::Vector3d& hi,
                          double* t = nullptr);
/// Distance [m] between segments p0..p1 and q0..q1; s and t get the nearest points' parameters.
double segmentSegmentDistance(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                              const Eigen::Vector3d& q0, const Eigen::Vector3d& q1,
                              double* s = nullptr, double* t = nullptr);

}  // namespace laserbt::motion
