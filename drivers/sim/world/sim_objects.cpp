#include "drivers/sim/world/sim_objects.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace laserbt::drivers::sim::world {

double partHalfExtent(const ObjectPart& part, const Eigen::Isometry3d& X_BasePart,
                      const Eigen::Vector3d& d) {
  const Eigen::Vector3d dl = X_BasePart.linear().transpose() * d;  // in the part frame
  switch (part.shape) {
    case PartShape::kBox:
      return 0.5 * (std::abs(dl.x()) * part.dims.x() + std::abs(dl.y()) * part.dims.y() +
                    std::abs(dl.z()) * part.dims.z());
    case PartShape::kSphere:
      return part.dims.x();
    case PartShape::kCylinder: {
      const double axial = std::min(1.0, std::abs(dl.z()));
      return part.dims.x() * std::sqrt(1.0 - axial * axial) + 0.5 * part.dims.y() * axial;
    }
    case PartShape::kCapsule:
      return part.dims.x() + 0.5 * part.dims.y() * std::abs(dl.z());
  }
  return 0.0;
}

bool partContains(const ObjectPart& part, const Eigen::Isometry3d& X_BasePart,
                  const Eigen::Vector3d& point_base, double margin) {
  const Eigen::Vector3d p = X_BasePart.inverse() * point_base;
  const double r = part.dims.x();
  switch (part.shape) {
    case PartShape::kBox:
      return (p.cwiseAbs() - part.dims / 2).maxCoeff() <= margin;
    case PartShape::kSphere:
      return p.norm() <= r + margin;
    case PartShape::kCylinder:
      return std::abs(p.z()) <= part.dims.y() / 2 + margin && p.head<2>().norm() <= r + margin;
    case PartShape::kCapsule: {
      const double z = std::clamp(p.z(), -part.dims.y() / 2, part.dims.y() / 2);
      return (p - Eigen::Vector3d(0, 0, z)).norm() <= r + margin;
    }
  }
  return false;
}

SimObjects::SimObjects(std::vector<WorldObject> objects, TableSpec table)
    : table_(std::move(table)) {
  objects_.reserve(objects.size());
  for (WorldObject& o : objects) {
    const Eigen::Isometry3d X = o.X_BaseObject;
    objects_.push_back({std::move(o), X});
  }
}

std::size_t SimObjects::size() const { return objects_.size(); }

int SimObjects::find(const std::string& name) const {
  for (std::size_t i = 0; i < objects_.size(); ++i) {
    if (objects_[i].spec.name == name) return static_cast<int>(i);
  }
  return -1;
}

const std::string& SimObjects::name(int object) const { return objects_.at(object).spec.name; }

const std::vector<ObjectPart>& SimObjects::parts(int object) const {
  return objects_.at(object).spec.parts;
}

Eigen::Isometry3d SimObjects::pose(int object) const {
  std::lock_guard lock(mutex_);
  return objects_.at(object).X_BaseObject;
}

void SimObjects::setPose(int object, const Eigen::Isometry3d& X_BaseObject) {
  std::lock_guard lock(mutex_);
  objects_.at(object).X_BaseObject = X_BaseObject;
}

std::optional<GraspCandidate> SimObjects::between(const Eigen::Isometry3d& X_BaseTool,
                                                  double opening, const JawGeometry& jaws) const {
  std::lock_guard lock(mutex_);
  const Eigen::Vector3d o = X_BaseTool.translation();
  const Eigen::Vector3d y = X_BaseTool.linear().col(1);
  const Eigen::Vector3d z = X_BaseTool.linear().col(2);
  constexpr int kSamples = 9;
  std::optional<GraspCandidate> best;
  double best_score = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < objects_.size(); ++i) {
    const Entry& e = objects_[i];
    if (!e.spec.graspable || static_cast<int>(i) == held_) continue;
    for (std::size_t k = 0; k < e.spec.parts.size(); ++k) {
      const ObjectPart& part = e.spec.parts[k];
      const Eigen::Isometry3d X_BasePart = e.X_BaseObject * part.X_ObjectPart;
      const Eigen::Vector3d c = X_BasePart.translation();
      const double lateral = (c - o).dot(y);  // offset of the part centre along the jaw axis
      const double width = 2.0 * partHalfExtent(part, X_BasePart, y);
      if (width >= opening || std::abs(lateral) > opening / 2) continue;
      // Slide along the jaw axis onto the part's centre plane, then walk back along the jaws.
      const Eigen::Vector3d on_line = o + lateral * y;
      for (int s = 0; s < kSamples; ++s) {
        const double back = jaws.length * s / (kSamples - 1);
        if (!partContains(part, X_BasePart, on_line - back * z, jaws.margin)) continue;
        const double score = std::abs(lateral) + back;
        if (score < best_score) {
          best_score = score;
          best = GraspCandidate{static_cast<int>(i), static_cast<int>(k), width};
        }
        break;
      }
    }
  }
  return best;
}

void SimObjects::attach(int object, const Eigen::Isometry3d& X_BaseTool) {
  std::lock_guard lock(mutex_);
  if (object < 0 || object >= static_cast<int>(objects_.size())) {
    throw std::out_of_range("SimObjects::attach: no object " + std::to_string(object));
  }
  held_ = object;
  X_ToolHeld_ = X_BaseTool.inverse() * objects_[object].X_BaseObject;
}

void SimObjects::release() {
  std::lock_guard lock(mutex_);
  if (held_ < 0) return;
  const int object = held_;
  held_ = -1;
  dropLocked(object);
}

int SimObjects::held() const {
  std::lock_guard lock(mutex_);
  return held_;
}

void SimObjects::followTool(const Eigen::Isometry3d& X_BaseTool) {
  std::lock_guard lock(mutex_);
  if (held_ >= 0) objects_[held_].X_BaseObject = X_BaseTool * X_ToolHeld_;
}

double SimObjects::lowestLocked(int object) const {
  const Entry& e = objects_.at(object);
  double lowest = std::numeric_limits<double>::infinity();
  for (const ObjectPart& part : e.spec.parts) {
    const Eigen::Isometry3d X = e.X_BaseObject * part.X_ObjectPart;
    lowest =
        std::min(lowest, X.translation().z() - partHalfExtent(part, X, Eigen::Vector3d::UnitZ()));
  }
  return lowest;
}

double SimObjects::restHeight(int object) const {
  std::lock_guard lock(mutex_);
  const Eigen::Vector3d c = objects_.at(object).X_BaseObject.translation();
  return table_.covers(c) ? table_.topZ() : table_.topZ() - table_.floor_below;
}

void SimObjects::dropLocked(int object) {
  Entry& e = objects_[object];
  const double ground = table_.covers(e.X_BaseObject.translation())
                            ? table_.topZ()
                            : table_.topZ() - table_.floor_below;
  e.X_BaseObject.translation().z() += ground - lowestLocked(object);
}

}  // namespace laserbt::drivers::sim::world
