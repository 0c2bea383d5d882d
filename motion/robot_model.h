#pragma once
// The arm as laserbt's motion layer sees it: an immutable model loaded from URDF (+ an optional
// SRDF subset for allowed collisions), with forward kinematics and the geometric Jacobian.
// Frames: every pose is X_BaseLink (pose of a link in `base_link`), metres and radians.

#include <Eigen/Geometry>

#include <array>
#include <string>
#include <utility>
#include <vector>

namespace laserbt::motion {

/// The arm has exactly six revolute joints between `base_link` and the tool frame.
inline constexpr int kArmDof = 6;
/// Arm joint positions [rad], velocities [rad/s] or accelerations [rad/s^2], in chain order.
using JointVector = Eigen::Matrix<double, kArmDof, 1>;
/// Geometric Jacobian of the tool origin in the base frame: rows 0..2 linear velocity [m/s],
/// rows 3..5 angular velocity [rad/s], per unit joint velocity [rad/s].
using Jacobian = Eigen::Matrix<double, 6, kArmDof>;

/// A capsule on a link: the set of points within `radius` [m] of the segment a..b, with a and b
/// in the link frame [m]. A sphere is a capsule with a == b.
struct LinkCapsule {
  int link = -1;  ///< index into RobotModel::linkNames()
  Eigen::Vector3d a = Eigen::Vector3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  double radius = 0.0;
};

/// Limits of one actuated joint, from the URDF <limit> element.
struct JointLimits {
  std::string name;
  double lower = 0.0;             ///< [rad] or [m]
  double upper = 0.0;             ///< [rad] or [m]
  double max_velocity = 0.0;      ///< [rad/s] or [m/s]
  double max_acceleration = 0.0;  ///< [rad/s^2] or [m/s^2] (laserbt's `acceleration` attribute)
};

/// Link dimensions of an arm whose inverse kinematics has a closed form: joint axes z, y, y, z,
/// y, z, offsets along the link z axes (joints 2..5 may also be offset along y, the shoulder and
/// elbow axis), joints 4..6 meeting at the wrist centre, and the tool frame a pure z offset from
/// joint 6. Distances in metres.
struct SphericalWristGeometry {
  double shoulder_height = 0.0;  ///< base_link origin -> joint 2 axis, along base z
  double upper_arm = 0.0;        ///< joint 2 -> joint 3
  double forearm = 0.0;          ///< joint 3 -> wrist centre (joint 5)
  double wrist_to_tool = 0.0;    ///< wrist centre -> tool origin, along tool z
  double lateral_offset = 0.0;   ///< sum of the y offsets of joints 2..5 (the elbow offset)
};

/// Options for loading a model.
struct RobotModelOptions {
  /// Used for arm joints whose <limit> has no `acceleration` attribute [rad/s^2].
  double default_acceleration = 2.0;
  /// Name of the tool frame (a link, usually massless) at the end of the arm chain.
  std::string tool_link = "tool";
  /// Name of the gripper's driving joint (not part of the arm chain); empty: no gripper.
  std::string gripper_joint = "gripper_joint";
};

/// Immutable robot model. Copyable; kinematics functions are const and thread-safe.
class RobotModel {
 public:
  /// Loads URDF from a file and an optional SRDF (only <disable_collisions> is read).
  /// Throws std::runtime_error naming the file and the offending element on a setup mistake
  /// (unreadable file, not six revolute joints to the tool, mesh or box collision geometry).
  static RobotModel fromUrdfFile(const std::string& urdf_path, const std::string& srdf_path = "",
                                 const RobotModelOptions& options = {});
  /// Same from strings; `source_name` is used in error messages.
  static RobotModel fromUrdfString(const std::string& urdf_xml, const std::string& srdf_xml = "",
                                   const RobotModelOptions& options = {},
                                   const std::string& source_name = "<urdf string>");
  /// The shipped reference arm (motion/models/assistive_arm.urdf + .srdf).
  static RobotModel reference();
  /// Directory of the shipped models (absolute, set at build time).
  static std::string modelsDirectory();

  const std::string& name() const { return name_; }

  // --- links -------------------------------------------------------------------------------
  const std::vector<std::string>& linkNames() const { return link_names_; }
  /// Index of a link by name, or -1.
  int linkIndex(const std::string& name) const;
  int toolLink() const { return tool_link_; }

  // --- joints ------------------------------------------------------------------------------
  const std::array<JointLimits, kArmDof>& armJoints() const { return arm_joints_; }
  const JointVector& lowerLimits() const { return lower_; }                  ///< [rad]
  const JointVector& upperLimits() const { return upper_; }                  ///< [rad]
  const JointVector& maxVelocities() const { return max_velocity_; }         ///< [rad/s]
  const JointVector& maxAccelerations() const { return max_acceleration_; }  ///< [rad/s^2]
  /// True when lower - tolerance <= q <= upper + tolerance for all joints [rad].
  bool withinLimits(const JointVector& q, double tolerance = 0.0) const;
  bool hasGripper() const { return gripper_variable_ >= 0; }
  /// Limits of the gripper driving joint (for the reference arm: 0..0.04 m per jaw).
  const JointLimits& gripperJoint() const { return gripper_limits_; }

  // --- collision geometry ------------------------------------------------------------------
  const std::vector<LinkCapsule>& collisionCapsules() const { return capsules_; }
  /// Link pairs (i < j) never checked against each other: links joined by at most one movable
  /// joint (rigid groups count as one), plus the SRDF's <disable_collisions>.
  const std::vector<std::pair<int, int>>& allowedCollisions() const { return allowed_; }
  bool collisionAllowed(int link_a, int link_b) const;
  /// For joint i: an upper bound [m] on the distance from joint i's axis to any collision
  /// surface it moves, over all configurations. A joint step of dq moves no robot surface point
  /// by more than sum_i reach_i * |dq_i|.
  const JointVector& jointReach() const { return joint_reach_; }

  // --- kinematics --------------------------------------------------------------------------
  /// Pose of every link X_BaseLink; `gripper` is the gripper joint position [m]. `poses` is
  /// resized to linkNames().size() (no allocation once sized).
  void linkPoses(const JointVector& q, double gripper, std::vector<Eigen::Isometry3d>& poses) const;
  /// X_BaseTool.
  Eigen::Isometry3d toolPose(const JointVector& q) const;
  /// Geometric Jacobian of the tool origin, base frame (see Jacobian).
  Jacobian jacobian(const JointVector& q) const;
  /// X_BaseTool and the Jacobian in one pass.
  void toolPoseAndJacobian(const JointVector& q, Eigen::Isometry3d& X_BaseTool, Jacobian& J) const;
  /// Linear velocity Jacobian (3 x 6) of a point p_Base [m] attached to link `link`.
  Eigen::Matrix<double, 3, kArmDof> pointJacobian(const JointVector& q, int link,
                                                  const Eigen::Vector3d& p_Base) const;

  /// Present when the arm has the closed-form structure (see SphericalWristGeometry).
  const SphericalWristGeometry* sphericalWrist() const {
    return has_spherical_wrist_ ? &wrist_ : nullptr;
  }

  /// Internal description of one URDF joint, in topological order (parents first).
  struct Joint {
    int parent_link = -1;
    int child_link = -1;
    Eigen::Isometry3d X_ParentJoint = Eigen::Isometry3d::Identity();
    Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();  ///< in the joint frame, unit
    enum class Type { kFixed, kRevolute, kPrismatic } type = Type::kFixed;
    int variable = -1;        ///< 0..5 arm joint, kArmDof gripper, -1 fixed
    double multiplier = 1.0;  ///< mimic: value = multiplier * variable + offset
    double offset = 0.0;
  };

 private:
  RobotModel() = default;

  std::string name_;
  std::vector<std::string> link_names_;
  std::vector<Joint> joints_;                 ///< topological order
  std::vector<int> link_parent_joint_;        ///< per link, index into joints_ or -1 (root)
  std::array<int, kArmDof> arm_joint_index_;  ///< into joints_
  std::vector<int> chain_;                    ///< joints_ indices root -> tool, in order
  std::vector<int> link_last_arm_joint_;      ///< per link: last arm joint moving it, or -1
  int tool_link_ = -1;
  int gripper_variable_ = -1;
  std::array<JointLimits, kArmDof> arm_joints_;
  JointLimits gripper_limits_;
  JointVector lower_, upper_, max_velocity_, max_acceleration_, joint_reach_;
  std::vector<LinkCapsule> capsules_;
  std::vector<std::pair<int, int>> allowed_;
  std::vector<char> allowed_matrix_;  ///< link_count^2
  bool has_spherical_wrist_ = false;
  SphericalWristGeometry wrist_;

  friend class RobotModelBuilder;
};

}  // namespace laserbt::motion
