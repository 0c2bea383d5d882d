#include "motion/reference_scene.h"

#include <stdexcept>

#include "motion/ik_solver.h"

namespace laserbt::motion {
namespace {
CollisionBox axisAlignedBox(std::string name, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi,
                            std::vector<std::string> ignored = {}) {
  CollisionBox box;
  box.name = std::move(name);
  box.X_BaseBox.translation() = 0.5 * (lo + hi);
  box.size = hi - lo;
  box.ignored_links = std::move(ignored);
  return box;
}
}  // namespace

std::vector<CollisionBox> referenceSceneBoxes(const ReferenceSceneParams& params) {
  std::vector<CollisionBox> boxes;
  boxes.push_back(axisAlignedBox("table", {0.0, -0.6, -params.table_thickness}, {0.8, 0.6, 0.0},
                                 {"base_link"}));
  if (params.include_user)
    boxes.push_back(axisAlignedBox("user", {0.95, -0.3, 0.0}, {1.4, 0.3, 0.9}));
  return boxes;
}

Eigen::AlignedBox3d referenceWorkspace() {
  return Eigen::AlignedBox3d(Eigen::Vector3d(0.15, -0.35, 0.0), Eigen::Vector3d(0.75, 0.35, 0.4));
}

JointVector referenceHomeConfiguration(const RobotModel& model) {
  const IkSolver ik(model);
  JointVector seed;
  seed << 0.0, 0.3, 1.6, 0.0, 1.2, 0.0;
  std::vector<JointVector> solutions;
  const auto elbow_up = [](const JointVector& q) { return q[2] > 0.0; };
  if (ik.solveTopGrasp({0.4, 0.0, 0.3}, seed, solutions, elbow_up) != IkStatus::kSuccess) {
    throw std::runtime_error("referenceHomeConfiguration: the model '" + model.name() +
                             "' cannot reach (0.4, 0, 0.3) with the tool pointing down");
  }
  return solutions.front();
}

}  // namespace laserbt::motion
