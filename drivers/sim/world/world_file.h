#pragma once
// The simulated world as a file: table, objects, paper keyboard, camera, robot base and the
// user's head. Schema: drivers/sim/world/README.md; the default is
// trees/worlds/reference_world.xml (DESIGN.md "The reference set-up").
//
// Frames: the file's poses are in its `world` frame; the loader converts everything to
// base_link (REP-103: metres, z up) with the <robot> pose, so every field below is in
// base_link. Angles are roll-pitch-yaw [rad], R = Rz(yaw) Ry(pitch) Rx(roll).

#include <Eigen/Geometry>

#include <stdexcept>
#include <string>
#include <vector>

#include "drivers/sim/scene.h"
#include "drivers/types.h"

namespace laserbt::drivers::sim::world {

/// A malformed world file; what() is "FILE:LINE: error: message".
class WorldFileError : public std::runtime_error {
 public:
  WorldFileError(const std::string& file, int line, const std::string& message);
  const std::string& file() const { return file_; }
  int line() const { return line_; }

 private:
  std::string file_;
  int line_;
};

/// Shapes an object part may have (the renderer's solids).
enum class PartShape { kBox, kSphere, kCylinder, kCapsule };

/// One solid of an object, rigidly attached to it.
struct ObjectPart {
  PartShape shape = PartShape::kBox;
  Eigen::Isometry3d X_ObjectPart = Eigen::Isometry3d::Identity();  ///< in the object frame
  /// Sizes [m]: box (x, y, z) full sizes; sphere (radius, -, -); cylinder and capsule
  /// (radius, length, -) with the axis along part z (capsule: length of the segment).
  Eigen::Vector3d dims{0.05, 0.05, 0.05};
  Material material;
};

/// A mass-less object of the paper's tasks (bread, bottle, block, container, ball, glass).
struct WorldObject {
  std::string name;
  Eigen::Isometry3d X_BaseObject = Eigen::Isometry3d::Identity();  ///< base_link
  std::vector<ObjectPart> parts;                                   ///< at least one
  bool graspable = true;  ///< false: the gripper's jaws never hold it (the table-fixed ones)
  int line = 0;           ///< line of its element in the file, for messages
};

/// One keyboard button (same meaning as perception/keyboard_layout.h).
struct KeyboardButtonSpec {
  std::string name;
  std::string label;                 ///< printed text; default from the name ("+x", "open")
  Eigen::Vector2d center{0.0, 0.0};  ///< in the keyboard (sheet) frame [m]
  double width = 0.105;              ///< along sheet x [m]
  double height = 0.099;             ///< along sheet y [m]
};

/// The paper keyboard: a printed sheet flat on the table.
struct KeyboardSpec {
  bool present = false;
  std::string name;
  std::string layout_path;  ///< the layout file it came from (absolute), empty when inline
  /// Sheet frame in base_link: origin at the sheet centre, x right and y up as read, z out.
  Eigen::Isometry3d X_BaseKeyboard = Eigen::Isometry3d::Identity();
  Eigen::Vector2d sheet_size{0.25, 0.53};  ///< [m]
  std::vector<KeyboardButtonSpec> buttons;
};

/// The table: a slab whose top face is the xy plane of X_BaseTable, and the room around it.
/// The file gives the table as x_min..x_max, y_min..y_max, top_z in its world frame.
struct TableSpec {
  /// Centre of the top face, z up, edges along its x and y; base_link. Default: the
  /// reference table (x 0..0.8, y -0.6..0.6, top at z = 0).
  Eigen::Isometry3d X_BaseTable = referencePose();
  Eigen::Vector2d size{0.8, 1.2};  ///< top face extents along table x, y [m]
  double thickness = 0.03;         ///< [m]
  double floor_below = 0.75;       ///< floor this far below the top [m]
  Material material = Material::wood();

  static Eigen::Isometry3d referencePose() {
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.translation() = Eigen::Vector3d(0.4, 0.0, 0.0);
    return X;
  }
  double topZ() const { return X_BaseTable.translation().z(); }  ///< [m] base_link
  /// Whether the vertical line through `point_base` [m, base_link] meets the table top.
  bool covers(const Eigen::Vector3d& point_base) const;
};

/// The camera: intrinsics, pose of its optical frame (z forward, x right, y down), rate.
struct CameraSpec {
  CameraIntrinsics intrinsics;
  Eigen::Isometry3d X_BaseCamera = Eigen::Isometry3d::Identity();
  double frame_rate_hz = 30.0;  ///< [Hz], > 0
};

/// The arm's base. base_link is the frame everything is expressed in, so this is only the
/// pose the file gave to convert from its world frame. The base stands upright (the file
/// gives x, y, z, yaw only), so "up" is the same in both frames.
struct RobotSpec {
  Eigen::Isometry3d X_WorldBase = Eigen::Isometry3d::Identity();
  std::vector<double> initial_joints;  ///< [rad or m]; empty = the arm's default
  std::string urdf;                    ///< path (absolute) or empty; for the daemon
};

/// The person: seat and head (the laser emitter).
struct UserSpec {
  Eigen::Vector3d head{1.05, 0.0, 0.45};  ///< laser origin [m] base_link
  /// Where the user looks at the start [m] base_link.
  Eigen::Vector3d initial_target{0.45, 0.0, 0.0};
  double tremor_amplitude = 0.003;  ///< head tremor bound per axis [rad] (simulated_user.h)
};

/// The fast-mode spot model (sim_world.h FastSpotParams).
struct SpotSpec {
  double noise = 0.002;  ///< sigma of the position noise per axis [m], >= 0
  double dropout = 0.0;  ///< probability that a visible spot is not reported, 0..1
};

/// A whole world file.
struct WorldDescription {
  std::string name;
  std::string source;  ///< file it was read from (or the name given to parseWorld)
  TableSpec table;
  std::vector<WorldObject> objects;
  KeyboardSpec keyboard;
  CameraSpec camera;
  RobotSpec robot;
  UserSpec user;
  SpotSpec spot;
  Lighting lighting;

  /// The object with this name, or nullptr.
  const WorldObject* find(const std::string& name) const;
  /// Centre of a keyboard button in base_link [m]. Throws std::out_of_range naming it.
  Eigen::Vector3d buttonCenter(const std::string& name) const;
};

/// Reads a world file. Relative paths inside it (keyboard layout, URDF) are relative to the
/// file's folder. Throws WorldFileError (file and line) on any problem, including a missing
/// file and errors inside a referenced keyboard layout.
WorldDescription loadWorldFile(const std::string& path);

/// Same from XML text; `source` names it in messages, `base_dir` resolves relative paths.
WorldDescription parseWorld(const std::string& xml, const std::string& source,
                            const std::string& base_dir = ".");

}  // namespace laserbt::drivers::sim::world
