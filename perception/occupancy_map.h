#pragma once
// Occupancy map (OctoMap) of the workspace, updated from filtered clouds within a per-frame
// time budget. OctoMap's plain insertPointCloud() of a 640x480 frame at 2 cm costs hundreds of
// milliseconds; this map keeps an update under ~10 ms by:
//  - taking the voxel-downsampled cloud (CloudFilter) instead of raw pixels;
//  - marking every endpoint occupied every frame (cheap, and objects appear at once);
//  - casting free-space rays for a rotating share of the points: point i is ray cast in frames
//    where i % clearing_phases == frame % clearing_phases, capped at max_rays_per_update, so
//    every part of the view is cleared every clearing_phases frames;
//  - lazy inner-node updates (leaves are exact; inner nodes are refreshed every
//    inner_update_period frames and before the tree is handed out).
// With prob_miss = 0.35 and clamping at 0.97 a removed object's cells turn free after six
// misses: 6 * clearing_phases frames (0.6 s at 30 Hz with 3 phases).

#include <Eigen/Core>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "perception/cloud_filters.h"

namespace octomap {
class OcTree;
}

namespace laserbt::perception {

struct OccupancyMapParams {
  double resolution_m = 0.02;  ///< leaf size [m]
  double max_range_m = 3.0;    ///< endpoints further from the sensor are ignored [m]
  double prob_hit = 0.7;       ///< occupancy probability update of an endpoint
  double prob_miss = 0.35;     ///< of a cell a ray passes through
  double clamp_min = 0.12;     ///< probability clamping (keeps the map able to change)
  double clamp_max = 0.97;
  int clearing_phases = 3;         ///< free-space clearing is spread over this many frames
  int max_rays_per_update = 2000;  ///< ray budget per update
  int inner_update_period = 10;    ///< frames between inner-node refreshes
};

enum class CellState { kUnknown, kFree, kOccupied };

struct OccupancyUpdateStats {
  int endpoints = 0;   ///< occupied cells updated
  int rays = 0;        ///< rays cast this frame
  int free_cells = 0;  ///< free cells updated
};

class OccupancyMap {
 public:
  /// Throws std::invalid_argument for a non-positive resolution or range, probabilities
  /// outside (0, 1) or hit <= 0.5 <= miss violated, clearing_phases < 1 or a ray budget < 0.
  explicit OccupancyMap(const OccupancyMapParams& params = {});
  ~OccupancyMap();
  OccupancyMap(OccupancyMap&&) noexcept;
  OccupancyMap& operator=(OccupancyMap&&) noexcept;

  /// Integrates one frame: `points` in base_link [m] (filtered), seen from `sensor_origin`
  /// (camera position in base_link [m]).
  OccupancyUpdateStats update(const Points& points, const Eigen::Vector3d& sensor_origin);

  /// State of the leaf containing `point` [m, base_link].
  CellState state(const Eigen::Vector3d& point) const;
  /// Centres of all occupied leaves [m, base_link].
  std::vector<Eigen::Vector3d> occupiedCells() const;
  /// The OctoMap tree (inner nodes refreshed first), e.g. for FCL collision checks.
  const octomap::OcTree& octree();
  /// Writes the tree in OctoMap's binary format; false on I/O failure.
  bool writeBinary(const std::string& path);
  void clear();
  const OccupancyMapParams& params() const { return params_; }

 private:
  struct Impl;
  OccupancyMapParams params_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace laserbt::perception
