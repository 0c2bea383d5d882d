#pragma once
// The movable objects of the simulated world: where each one is, which one the gripper holds,
// and where a released one comes to rest. Objects are mass-less: a held object moves rigidly
// with the tool; a released one drops straight down (keeping x, y and orientation) until its
// lowest point touches the table top, or the floor when it is not over the table. Objects do
// not stack or collide with each other. Thread-safe (one mutex).

#include <Eigen/Geometry>

#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "drivers/sim/world/world_file.h"

namespace laserbt::drivers::sim::world {

/// Half the extent of a part along the unit direction `d` (base_link), measured from the
/// part's centre: its support function. [m]
double partHalfExtent(const ObjectPart& part, const Eigen::Isometry3d& X_BasePart,
                      const Eigen::Vector3d& d);
/// Whether `point_base` [m] lies inside the part inflated by `margin` [m].
bool partContains(const ObjectPart& part, const Eigen::Isometry3d& X_BasePart,
                  const Eigen::Vector3d& point_base, double margin);

/// What the jaws would close on.
struct GraspCandidate {
  int object = -1;     ///< index into SimObjects
  int part = -1;       ///< index into the object's parts
  double width = 0.0;  ///< the part's extent between the jaws (along tool y) [m]
};

/// Geometry of the jaws in the tool frame (z out of the gripper, jaws closing along y).
struct JawGeometry {
  double length = 0.04;   ///< how far the jaws reach back from the tips, along -z [m]
  double margin = 0.005;  ///< a part this close to the jaw line still counts as between [m]
};

class SimObjects {
 public:
  /// Objects start where the file put them (not dropped: the file is trusted).
  SimObjects(std::vector<WorldObject> objects, TableSpec table);

  std::size_t size() const;
  /// Index of the object with this name, or -1.
  int find(const std::string& name) const;
  const std::string& name(int object) const;
  const std::vector<ObjectPart>& parts(int object) const;
  /// Pose of the object now [base_link].
  Eigen::Isometry3d pose(int object) const;
  /// Moves an object (tests, resets). Does not drop it.
  void setPose(int object, const Eigen::Isometry3d& X_BaseObject);

  /// The graspable part nearest to the jaw line whose extent along tool y is below
  /// `opening` [m], which the jaws (tool origin back along -z for `jaws.length`) pass
  /// through. nullopt when nothing is between the jaws. The held object is skipped.
  std::optional<GraspCandidate> between(const Eigen::Isometry3d& X_BaseTool, double opening,
                                        const JawGeometry& jaws) const;

  /// Makes `object` follow the tool rigidly from its current relative pose.
  void attach(int object, const Eigen::Isometry3d& X_BaseTool);
  /// Lets go of the held object, which drops to rest. No-op when nothing is held.
  void release();
  /// The held object, or -1.
  int held() const;
  /// Moves the held object with the tool.
  void followTool(const Eigen::Isometry3d& X_BaseTool);

  /// Height [m, base_link] the lowest point of `object` would have at rest where it is now.
  double restHeight(int object) const;

 private:
  struct Entry {
    WorldObject spec;
    Eigen::Isometry3d X_BaseObject;
  };
  void dropLocked(int object);
  double lowestLocked(int object) const;

  std::vector<Entry> objects_;
  TableSpec table_;
  int held_ = -1;
  Eigen::Isometry3d X_ToolHeld_ = Eigen::Isometry3d::Identity();
  mutable std::mutex mutex_;
};

}  // namespace laserbt::drivers::sim::world
