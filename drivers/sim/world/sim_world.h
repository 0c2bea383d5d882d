#pragma once
// The whole simulated world on a ManualClock: the arm, the gripper, the objects, the
// simulated user with the laser, and the spot -- either straight from the laser ray (fast
// mode) or in rendered camera frames (rendered mode).
//
// step(dt) advances the clock by dt and then, in this order: the arm; the link shapes and the
// tool pose from the injected kinematics; the gripper and the held object; the user's script
// and gaze; the scene's primitives; the laser ray; and, when a frame time (camera rate,
// 30 Hz by default) was crossed, one spot sample (fast mode) or one camera snapshot
// (rendered mode), stamped with the clock's time after the step.
//
// The laser makes a spot only on the table, the keyboard, an object or the arm: a ray that
// meets nothing (looking away) or only the room (floor, wall: off the table) gives none.
//
// Threads: step() runs on one thread; the devices (arm(), gripper(), camera()) and the
// read-outs (laserHit(), latestSpot(), armGeometry()) may be used from others. user(),
// objects() setters and scene() are for the stepping thread only.

#include <Eigen/Geometry>

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/clock.h"
#include "drivers/sim/camera_renderer.h"
#include "drivers/sim/scene.h"
#include "drivers/sim/world/arm_geometry.h"
#include "drivers/sim/world/sim_arm.h"
#include "drivers/sim/world/sim_camera.h"
#include "drivers/sim/world/sim_gripper.h"
#include "drivers/sim/world/sim_objects.h"
#include "drivers/sim/world/simulated_user.h"
#include "drivers/sim/world/world_file.h"

namespace laserbt::drivers::sim::world {

enum class SpotMode {
  kFast,      ///< no rendering: spot samples from the ray hit, with noise and dropout
  kRendered,  ///< camera() renders frames; spot samples are still filled, noise-free
};

/// Fast-mode spot model. Defaults: 2 mm noise, no dropout.
struct FastSpotParams {
  double position_noise = 0.002;     ///< sigma of the Gaussian noise per axis [m], >= 0
  double dropout_probability = 0.0;  ///< chance a visible spot is not reported, 0..1
};

/// What the laser ray met.
enum class SurfaceKind { kNone, kTable, kKeyboard, kObject, kArm, kRoom };

struct LaserHit {
  SurfaceKind surface = SurfaceKind::kNone;  ///< kNone: the ray met nothing
  Eigen::Vector3d point{0, 0, 0};            ///< [m] base_link
  Eigen::Vector3d normal{0, 0, 1};           ///< unit, base_link
  int object = -1;                           ///< SimObjects index when surface == kObject
  /// A spot is there (table, keyboard, object or arm).
  bool spot() const { return surface != SurfaceKind::kNone && surface != SurfaceKind::kRoom; }
};

/// One spot report at a camera frame time.
struct SpotSample {
  Timestamp stamp{0};              ///< world clock
  std::uint64_t sequence = 0;      ///< frame number (0 = no frame yet)
  bool visible = false;            ///< a spot is reported (on a spot surface, in view, not dropped)
  Eigen::Vector3d point{0, 0, 0};  ///< reported spot [m] base_link, noise included
  Eigen::Vector2d pixel{0, 0};     ///< projection of `point` [px]
  Eigen::Vector3d true_point{0, 0, 0};  ///< where the laser really hit [m] base_link
  SurfaceKind surface = SurfaceKind::kNone;
};

/// Parameters of SimWorld. The world file supplies geometry; these the behaviour.
struct SimWorldParams {
  SpotMode mode = SpotMode::kFast;
  FastSpotParams fast;
  SimArmParams arm;  ///< initial_position from the world file's <robot> when empty here
  SimGripperParams gripper;
  UserParams user;           ///< head from the world file's <user>
  SensorNoise camera_noise;  ///< rendered mode
  std::uint64_t seed = 1;    ///< spot noise, dropout, user tremor, camera noise
  Material arm_material = Material::plain({0.25, 0.25, 0.28});
  double laser_power = 1.0;  ///< relative to a 1 mW pointer (rendered mode)
  Timestamp start{0};        ///< initial clock time
};

/// The defaults above with what the world file sets: user tremor (<user tremor>) and the
/// fast-mode spot noise and dropout (<spot>).
SimWorldParams paramsFromWorld(const WorldDescription& world);

class SimWorld {
 public:
  /// Throws std::invalid_argument on an empty `geometry` function or bad parameters (the
  /// message names the value), and what the devices' constructors throw.
  SimWorld(WorldDescription world, SimWorldParams params, ArmGeometryFn geometry);
  ~SimWorld();
  SimWorld(const SimWorld&) = delete;
  SimWorld& operator=(const SimWorld&) = delete;

  /// Advances the world by `dt` (> 0; non-positive steps are ignored).
  void step(Duration dt);

  ManualClock& clock();
  SimArm& arm();
  SimGripper& gripper();
  SimulatedUser& user();
  SimCamera& camera();
  SimObjects& objects();
  const WorldDescription& description() const;
  /// Camera pose and intrinsics as the world file gives them.
  const CameraParams& cameraParams() const;

  /// The laser ray's hit after the last step.
  LaserHit laserHit() const;
  /// The newest spot sample (sequence 0 until the first frame time).
  SpotSample latestSpot() const;
  /// Tool pose and link shapes after the last step [base_link].
  ArmGeometry armGeometry() const;
  /// The scene as of the last step (stepping thread only).
  const Scene& scene() const;
  /// Projects a point [m, base_link] to the camera; nullopt behind it.
  std::optional<Eigen::Vector2d> project(const Eigen::Vector3d& point_base) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace laserbt::drivers::sim::world
