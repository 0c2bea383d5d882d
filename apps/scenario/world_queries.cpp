#include "apps/scenario/world_queries.h"

#include <algorithm>
#include <limits>

namespace laserbt::apps::scenario {

namespace world = drivers::sim::world;

Eigen::Vector3d objectTop(const world::SimObjects& objects, int object) {
  const Eigen::Isometry3d X_BaseObject = objects.pose(object);
  double top = -std::numeric_limits<double>::infinity();
  for (const world::ObjectPart& part : objects.parts(object)) {
    const Eigen::Isometry3d X_BasePart = X_BaseObject * part.X_ObjectPart;
    top = std::max(top, X_BasePart.translation().z() +
                            world::partHalfExtent(part, X_BasePart, Eigen::Vector3d::UnitZ()));
  }
  return {X_BaseObject.translation().x(), X_BaseObject.translation().y(), top};
}

InsideCheck insideCheck(const world::SimObjects& objects, int object, int container) {
  const Eigen::Isometry3d X_BaseContainer = objects.pose(container);
  Eigen::AlignedBox3d box;
  for (const world::ObjectPart& part : objects.parts(container)) {
    const Eigen::Isometry3d X_BasePart = X_BaseContainer * part.X_ObjectPart;
    const Eigen::Vector3d c = X_BaseContainer.inverse() * X_BasePart.translation();
    for (int axis = 0; axis < 3; ++axis) {
      const Eigen::Vector3d d = X_BaseContainer.linear().col(axis);
      Eigen::Vector3d lo = c, hi = c;
      lo[axis] -= world::partHalfExtent(part, X_BasePart, -d);
      hi[axis] += world::partHalfExtent(part, X_BasePart, d);
      box.extend(lo);
      box.extend(hi);
    }
  }
  InsideCheck out;
  out.p_Container = X_BaseContainer.inverse() * objects.pose(object).translation();
  out.inside = box.contains(out.p_Container);
  return out;
}

}  // namespace laserbt::apps::scenario
