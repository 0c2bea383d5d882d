#include "perception/occupancy_map.h"

#include <octomap/OcTree.h>

#include <stdexcept>

namespace laserbt::perception {

struct OccupancyMap::Impl {
  explicit Impl(double resolution) : tree(resolution) {}
  octomap::OcTree tree;
  octomap::KeySet occupied;
  octomap::KeySet free;
  octomap::KeyRay ray;
  std::uint64_t frame = 0;
  bool inner_dirty = false;
};

OccupancyMap::OccupancyMap(const OccupancyMapParams& p) : params_(p) {
  auto bad = [](const std::string& what, double v) {
    throw std::invalid_argument("OccupancyMap: " + what + ", got " + std::to_string(v));
  };
  if (!(p.resolution_m > 0.0)) bad("resolution_m must be > 0", p.resolution_m);
  if (!(p.max_range_m > 0.0)) bad("max_range_m must be > 0", p.max_range_m);
  if (!(p.prob_hit > 0.5 && p.prob_hit < 1.0)) bad("prob_hit must be in (0.5, 1)", p.prob_hit);
  if (!(p.prob_miss > 0.0 && p.prob_miss < 0.5)) bad("prob_miss must be in (0, 0.5)", p.prob_miss);
  if (!(p.clamp_min > 0.0 && p.clamp_min < 0.5)) bad("clamp_min must be in (0, 0.5)", p.clamp_min);
  if (!(p.clamp_max > 0.5 && p.clamp_max < 1.0)) bad("clamp_max must be in (0.5, 1)", p.clamp_max);
  if (p.clearing_phases < 1) bad("clearing_phases must be >= 1", p.clearing_phases);
  if (p.max_rays_per_update < 0) bad("max_rays_per_update must be >= 0", p.max_rays_per_update);
  if (p.inner_update_period < 1) bad("inner_update_period must be >= 1", p.inner_update_period);
  impl_ = std::make_unique<Impl>(p.resolution_m);
  impl_->tree.setProbHit(p.prob_hit);
  impl_->tree.setProbMiss(p.prob_miss);
  impl_->tree.setClampingThresMin(p.clamp_min);
  impl_->tree.setClampingThresMax(p.clamp_max);
}

OccupancyMap::~OccupancyMap() = default;
OccupancyMap::OccupancyMap(OccupancyMap&&) noexcept = default;
OccupancyMap& OccupancyMap::operator=(OccupancyMap&&) noexcept = default;

OccupancyUpdateStats OccupancyMap::update(const Points& points,
                                          const Eigen::Vector3d& sensor_origin) {
  OccupancyUpdateStats stats;
  Impl& m = *impl_;
  m.occupied.clear();
  m.free.clear();
  const octomap::point3d origin(static_cast<float>(sensor_origin.x()),
                                static_cast<float>(sensor_origin.y()),
                                static_cast<float>(sensor_origin.z()));
  const auto phase = static_cast<std::size_t>(m.frame % params_.clearing_phases);
  const auto phases = static_cast<std::size_t>(params_.clearing_phases);
  const double max_range2 = params_.max_range_m * params_.max_range_m;
  // Spread the budget evenly over the view: take every k-th point of this phase.
  const std::size_t phase_points = (points.size() + phases - 1 - phase) / phases;
  const std::size_t budget = static_cast<std::size_t>(params_.max_rays_per_update);
  const std::size_t step =
      budget == 0 ? 0 : std::max<std::size_t>(1, (phase_points + budget - 1) / budget);
  std::size_t phase_index = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3f& p = points[i];
    if ((p.cast<double>() - sensor_origin).squaredNorm() > max_range2) continue;
    const octomap::point3d end(p.x(), p.y(), p.z());
    octomap::OcTreeKey key;
    if (!m.tree.coordToKeyChecked(end, key)) continue;
    m.occupied.insert(key);
    if (i % phases != phase) continue;
    const bool cast =
        step != 0 && phase_index % step == 0 && stats.rays < params_.max_rays_per_update;
    ++phase_index;
    if (!cast) continue;
    if (m.tree.computeRayKeys(origin, end, m.ray)) {
      ++stats.rays;
      m.free.insert(m.ray.begin(), m.ray.end());
    }
  }
  for (const octomap::OcTreeKey& k : m.free) {
    if (m.occupied.count(k) != 0) continue;
    m.tree.updateNode(k, false, true);
    ++stats.free_cells;
  }
  for (const octomap::OcTreeKey& k : m.occupied) m.tree.updateNode(k, true, true);
  stats.endpoints = static_cast<int>(m.occupied.size());
  m.inner_dirty = true;
  ++m.frame;
  if (m.frame % static_cast<std::uint64_t>(params_.inner_update_period) == 0) {
    m.tree.updateInnerOccupancy();
    m.inner_dirty = false;
  }
  return stats;
}

CellState OccupancyMap::state(const Eigen::Vector3d& point) const {
  octomap::OcTreeKey key;
  if (!impl_->tree.coordToKeyChecked(
          octomap::point3d(static_cast<float>(point.x()), static_cast<float>(point.y()),
                           static_cast<float>(point.z())),
          key)) {
    return CellState::kUnknown;
  }
  const octomap::OcTreeNode* node = impl_->tree.search(key);
  if (node == nullptr) return CellState::kUnknown;
  return impl_->tree.isNodeOccupied(node) ? CellState::kOccupied : CellState::kFree;
}

std::vector<Eigen::Vector3d> OccupancyMap::occupiedCells() const {
  std::vector<Eigen::Vector3d> cells;
  const octomap::OcTree& t = impl_->tree;
  for (auto it = t.begin_leafs(), end = t.end_leafs(); it != end; ++it) {
    if (!t.isNodeOccupied(*it)) continue;
    cells.emplace_back(it.getX(), it.getY(), it.getZ());
  }
  return cells;
}

const octomap::OcTree& OccupancyMap::octree() {
  if (impl_->inner_dirty) {
    impl_->tree.updateInnerOccupancy();
    impl_->inner_dirty = false;
  }
  return impl_->tree;
}

bool OccupancyMap::writeBinary(const std::string& path) {
  octree();
  return impl_->tree.writeBinary(path);
}

void OccupancyMap::clear() {
  impl_->tree.clear();
  impl_->frame = 0;
  impl_->inner_dirty = false;
}

}  // namespace laserbt::perception
