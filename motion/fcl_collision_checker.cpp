#include "motion/fcl_collision_checker.h"

#include <fcl/geometry/octree/octree.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/capsule.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/collision_object.h>
#include <octomap/OcTree.h>

#include <stdexcept>
#include <vector>

namespace laserbt::motion {

struct FclCollisionChecker::Impl {
  struct RobotShape {
    std::unique_ptr<fcl::CollisionObjectd> object;
    Eigen::Isometry3d X_LinkShape;
    int link;
  };
  struct WorldShape {
    std::unique_ptr<fcl::CollisionObjectd> object;
    std::vector<char> ignores;  ///< per link
  };
  const RobotModel& model;
  FclCheckerParams params;
  std::vector<RobotShape> robot;
  std::vector<std::pair<int, int>> self_pairs;
  std::vector<WorldShape> world;
  std::shared_ptr<const octomap::OcTree> tree;
  mutable std::vector<Eigen::Isometry3d> poses;
  mutable std::uint64_t checks = 0;

  Impl(const RobotModel& m, FclCheckerParams p) : model(m), params(p) {}
};

FclCollisionChecker::FclCollisionChecker(const RobotModel& model, FclCheckerParams params)
    : impl_(std::make_unique<Impl>(model, params)) {
  if (impl_->params.gripper_position < 0.0)
    impl_->params.gripper_position = model.gripperJoint().upper;
  const auto& caps = model.collisionCapsules();
  for (const auto& c : caps) {
    Impl::RobotShape shape;
    shape.link = c.link;
    shape.X_LinkShape = Eigen::Isometry3d::Identity();
    shape.X_LinkShape.translation() = 0.5 * (c.a + c.b);
    const Eigen::Vector3d axis = c.b - c.a;
    const double r = c.radius + params.robot_padding;
    std::shared_ptr<fcl::CollisionGeometryd> geometry;
    if (axis.norm() < 1e-12) {
      geometry = std::make_shared<fcl::Sphered>(r);
    } else {
      shape.X_LinkShape.linear() =
          Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), axis).toRotationMatrix();
      geometry = std::make_shared<fcl::Capsuled>(r, axis.norm());
    }
    shape.object = std::make_unique<fcl::CollisionObjectd>(geometry);
    impl_->robot.push_back(std::move(shape));
  }
  for (std::size_t i = 0; i < caps.size(); ++i) {
    for (std::size_t j = i + 1; j < caps.size(); ++j) {
      if (caps[i].link != caps[j].link && !model.collisionAllowed(caps[i].link, caps[j].link)) {
        impl_->self_pairs.emplace_back(static_cast<int>(i), static_cast<int>(j));
      }
    }
  }
}

FclCollisionChecker::~FclCollisionChecker() = default;

void FclCollisionChecker::addBox(const CollisionBox& box) {
  if (!(box.size.array() > 0.0).all()) {
    throw std::invalid_argument("FclCollisionChecker: box '" + box.name +
                                "' needs a positive size");
  }
  Impl::WorldShape shape;
  shape.ignores.assign(impl_->model.linkNames().size(), 0);
  for (const auto& name : box.ignored_links) {
    const int link = impl_->model.linkIndex(name);
    if (link < 0) {
      throw std::invalid_argument("FclCollisionChecker: box '" + box.name +
                                  "' ignores unknown link '" + name + "'");
    }
    shape.ignores[link] = 1;
  }
  auto geometry = std::make_shared<fcl::Boxd>(box.size);
  shape.object = std::make_unique<fcl::CollisionObjectd>(geometry, box.X_BaseBox);
  shape.object->computeAABB();
  impl_->world.push_back(std::move(shape));
}

void FclCollisionChecker::setOccupancy(std::shared_ptr<const octomap::OcTree> tree) {
  // Replace a previous octree (the last world entry flagged by a null ignore list).
  for (auto it = impl_->world.begin(); it != impl_->world.end(); ++it) {
    if (it->ignores.empty()) {
      impl_->world.erase(it);
      break;
    }
  }
  impl_->tree = std::move(tree);
  if (!impl_->tree) return;
  Impl::WorldShape shape;
  auto geometry = std::make_shared<fcl::OcTreed>(impl_->tree);
  shape.object = std::make_unique<fcl::CollisionObjectd>(geometry);
  shape.object->computeAABB();
  impl_->world.push_back(std::move(shape));
}

bool FclCollisionChecker::inCollision(const JointVector& q) const {
  Impl& d = *impl_;
  ++d.checks;
  d.model.linkPoses(q, d.params.gripper_position, d.poses);
  for (auto& s : d.robot) {
    s.object->setTransform(d.poses[s.link] * s.X_LinkShape);
    s.object->computeAABB();
  }
  const fcl::CollisionRequestd request;
  for (const auto& s : d.robot) {
    for (const auto& w : d.world) {
      if (!w.ignores.empty() && w.ignores[s.link]) continue;
      fcl::CollisionResultd result;
      if (fcl::collide(s.object.get(), w.object.get(), request, result) > 0) return true;
    }
  }
  if (d.params.self_collision) {
    for (const auto& [i, j] : d.self_pairs) {
      fcl::CollisionResultd result;
      if (fcl::collide(d.robot[i].object.get(), d.robot[j].object.get(), request, result) > 0) {
        return true;
      }
    }
  }
  return false;
}

std::uint64_t FclCollisionChecker::checkCount() const { return impl_->checks; }

}  // namespace laserbt::motion
