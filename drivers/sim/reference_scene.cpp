#include "drivers/sim/reference_scene.h"

namespace laserbt::drivers::sim {
namespace {

Eigen::Isometry3d at(double x, double y, double z, double yaw = 0.0) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  X.translation() = Eigen::Vector3d(x, y, z);
  return X;
}

}  // namespace

Eigen::Isometry3d ReferenceSceneOptions::defaultKeyboardPose() {
  return at(0.45, 0.50, 0.0005, M_PI / 2.0);
}

Scene makeReferenceScene(const ReferenceSceneOptions& options) {
  Scene scene;
  scene.lighting = options.lighting;
  // Floor 0.75 m below the table top, and the table top: a 3 cm slab whose top face is z = 0
  // (one primitive: every extra full-screen primitive costs a ray test per pixel).
  scene.add(Primitive::rectangle(at(0.4, 0.0, -0.75), 6.0, 6.0, options.floor));
  scene.add(Primitive::box(at(0.4, 0.0, -0.015), Eigen::Vector3d(0.8, 1.2, 0.03), options.table));
  // A wall across the far end of the table (y = 2), facing the pole camera, so that rays
  // above the table meet something.
  Eigen::Isometry3d wall = Eigen::Isometry3d::Identity();
  wall.linear() = Eigen::AngleAxisd(M_PI / 2.0, Eigen::Vector3d::UnitX()).toRotationMatrix();
  wall.translation() = Eigen::Vector3d(0.4, 2.0, 0.75);
  scene.add(Primitive::rectangle(wall, 4.0, 3.0, Material::plain({0.70, 0.70, 0.66})));
  if (options.keyboard) {
    const int image = scene.addImage(makeKeyboardImage(options.keyboard_print));
    scene.add(Primitive::rectangle(options.X_BaseKeyboard, options.keyboard_print.sheet_size.x(),
                                   options.keyboard_print.sheet_size.y(),
                                   Material::printed(image)));
  }
  if (options.objects) {
    scene.add(Primitive::box(at(0.55, -0.20, 0.04, 0.3), Eigen::Vector3d(0.08, 0.12, 0.08),
                             Material::plain({0.20, 0.35, 0.60})));
    scene.add(Primitive::cylinder(at(0.35, 0.20, 0.11), 0.035, 0.22,
                                  Material::glossy({0.10, 0.45, 0.15})));
    scene.add(Primitive::sphere(Eigen::Vector3d(0.65, 0.15, 0.04), 0.04,
                                Material::plain({0.85, 0.75, 0.20})));
  }
  return scene;
}

}  // namespace laserbt::drivers::sim
