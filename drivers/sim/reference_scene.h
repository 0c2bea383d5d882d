#pragma once
// The reference table-top world of DESIGN.md as a Scene: floor, table (x 0..0.8, y -0.6..0.6,
// top at z = 0), the paper keyboard beside the workspace and a few everyday objects.

#include <Eigen/Geometry>

#include "drivers/sim/scene.h"
#include "drivers/sim/textures.h"

namespace laserbt::drivers::sim {

/// Options of the reference world. Defaults: wooden table, keyboard at (0.45, 0.50), three
/// objects (a box, a bottle-like cylinder, a ball) in the workspace, office light.
struct ReferenceSceneOptions {
  Material table = Material::wood();
  Material floor = Material::tiles();
  bool keyboard = true;
  /// Pose of the keyboard sheet frame (see KeyboardPrint) in base_link.
  Eigen::Isometry3d X_BaseKeyboard = defaultKeyboardPose();
  KeyboardPrint keyboard_print = KeyboardPrint::paperDefault();
  bool objects = true;
  Lighting lighting;

  /// Sheet centre at (0.45, 0.50, 0.0005) [m], flat on the table, turned to be read by the
  /// user at the far edge (x = 1.05) facing -x: sheet +x along base +y, sheet +y along base -x
  /// (a rotation of +90 degrees about z), so the 5 rows run along base x.
  static Eigen::Isometry3d defaultKeyboardPose();
};

/// Builds the reference world (about 10 primitives).
Scene makeReferenceScene(const ReferenceSceneOptions& options = {});

}  // namespace laserbt::drivers::sim
