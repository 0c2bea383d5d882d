#include "drivers/sim/scene.h"

#include <sstream>
#include <stdexcept>

#include "drivers/sim/geometry_detail.h"

namespace laserbt::drivers::sim {

Material Material::plain(const Eigen::Vector3d& color) {
  Material m;
  m.color = color;
  return m;
}

Material Material::white() {
  Material m = plain({0.85, 0.85, 0.83});
  m.scattering = 1.5;
  return m;
}

Material Material::black() {
  Material m = plain({0.035, 0.035, 0.04});
  m.specular = 0.04;
  m.shininess = 20.0;
  m.scattering = 0.4;
  return m;
}

Material Material::glossy(const Eigen::Vector3d& color) {
  Material m = plain(color);
  m.specular = 0.8;
  m.shininess = 120.0;
  m.scattering = 0.3;
  return m;
}

Material Material::wood() {
  Material m;
  m.pattern = Pattern::kWood;
  m.color = {0.55, 0.36, 0.18};
  m.color2 = {0.36, 0.21, 0.09};
  m.pattern_scale = 0.012;
  m.specular = 0.08;
  m.shininess = 30.0;
  m.scattering = 1.0;
  return m;
}

Material Material::cloth(const Eigen::Vector3d& warp, const Eigen::Vector3d& weft) {
  Material m;
  m.pattern = Pattern::kCloth;
  m.color = warp;
  m.color2 = weft;
  m.pattern_scale = 0.006;
  m.scattering = 1.2;
  return m;
}

Material Material::tiles() {
  Material m;
  m.pattern = Pattern::kTiles;
  m.color = {0.62, 0.56, 0.46};
  m.color2 = {0.30, 0.30, 0.30};
  m.pattern_scale = 0.15;
  m.specular = 0.15;
  m.shininess = 60.0;
  return m;
}

Material Material::checker() {
  Material m;
  m.pattern = Pattern::kChecker;
  m.color = {0.80, 0.78, 0.70};
  m.color2 = {0.12, 0.20, 0.35};
  m.pattern_scale = 0.03;
  return m;
}

Material Material::printed(int image_index) {
  Material m;
  m.pattern = Pattern::kImage;
  m.image = image_index;
  m.color = {1.0, 1.0, 1.0};
  m.scattering = 1.5;
  return m;
}

Material Material::led(const Eigen::Vector3d& emission) {
  Material m = plain({0.1, 0.1, 0.1});
  m.emission = emission;
  m.specular = 0.5;
  m.shininess = 80.0;
  return m;
}

Primitive Primitive::rectangle(const Eigen::Isometry3d& X_BaseShape, double size_x, double size_y,
                               const Material& material) {
  return Primitive{Shape::kRectangle, X_BaseShape, Eigen::Vector3d(size_x, size_y, 0.0), material};
}

Primitive Primitive::box(const Eigen::Isometry3d& X_BaseShape, const Eigen::Vector3d& size,
                         const Material& material) {
  return Primitive{Shape::kBox, X_BaseShape, size, material};
}

Primitive Primitive::sphere(const Eigen::Vector3d& center, double radius,
                            const Material& material) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = center;
  return Primitive{Shape::kSphere, X, Eigen::Vector3d(radius, 0.0, 0.0), material};
}

Primitive Primitive::cylinder(const Eigen::Isometry3d& X_BaseShape, double radius, double length,
                              const Material& material) {
  return Primitive{Shape::kCylinder, X_BaseShape, Eigen::Vector3d(radius, length, 0.0), material};
}

Primitive Primitive::capsule(const Eigen::Isometry3d& X_BaseShape, double radius, double length,
                             const Material& material) {
  return Primitive{Shape::kCapsule, X_BaseShape, Eigen::Vector3d(radius, length, 0.0), material};
}

int Scene::add(const Primitive& primitive) {
  primitives.push_back(primitive);
  return static_cast<int>(primitives.size()) - 1;
}

int Scene::addImage(TextureImage image) {
  images.push_back(std::move(image));
  return static_cast<int>(images.size()) - 1;
}

std::optional<RayHit> castRay(const Scene& scene, const Eigen::Vector3d& origin,
                              const Eigen::Vector3d& direction, double max_distance) {
  const double len = direction.norm();
  if (!(len > 0.0)) {
    std::ostringstream msg;
    msg << "castRay: direction must be non-zero, got (" << direction.transpose() << ")";
    throw std::invalid_argument(msg.str());
  }
  const Eigen::Vector3d d = direction / len;
  double best = max_distance;
  int best_index = -1;
  for (std::size_t i = 0; i < scene.primitives.size(); ++i) {
    const Primitive& p = scene.primitives[i];
    const Eigen::Isometry3d X_ShapeBase = p.X_BaseShape.inverse();
    const Eigen::Vector3d o_s = X_ShapeBase * origin;
    const Eigen::Vector3d d_s = X_ShapeBase.linear() * d;
    const double t = detail::hitShape(p.shape, detail::halfDims(p), o_s, d_s, 1e-9);
    if (t < best) {
      best = t;
      best_index = static_cast<int>(i);
    }
  }
  if (best_index < 0) return std::nullopt;
  const Primitive& p = scene.primitives[static_cast<std::size_t>(best_index)];
  const Eigen::Isometry3d X_ShapeBase = p.X_BaseShape.inverse();
  RayHit hit;
  hit.distance = best;
  hit.point = origin + best * d;
  hit.primitive = best_index;
  Eigen::Vector3d n_s = Eigen::Vector3d::UnitZ();
  double u = 0.0;
  double v = 0.0;
  detail::surfaceAt(p.shape, detail::halfDims(p), X_ShapeBase * hit.point, X_ShapeBase.linear() * d,
                    n_s, u, v);
  hit.normal = (p.X_BaseShape.linear() * n_s).normalized();
  return hit;
}

Eigen::Isometry3d lookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target) {
  const Eigen::Vector3d forward = target - eye;
  const Eigen::Vector3d z = forward.normalized();
  const Eigen::Vector3d up(0.0, 0.0, 1.0);
  const Eigen::Vector3d x_raw = z.cross(up);  // image right
  if (!(forward.norm() > 1e-12) || x_raw.norm() < 1e-9) {
    std::ostringstream msg;
    msg << "lookAt: cannot aim from eye (" << eye.transpose() << ") at target ("
        << target.transpose() << "): same point or straight up/down";
    throw std::invalid_argument(msg.str());
  }
  const Eigen::Vector3d x = x_raw.normalized();
  const Eigen::Vector3d y = z.cross(x);  // image down
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear().col(0) = x;
  X.linear().col(1) = y;
  X.linear().col(2) = z;
  X.translation() = eye;
  return X;
}

}  // namespace laserbt::drivers::sim
