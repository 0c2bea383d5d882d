#include "motion/collision_world.h"

#include <octomap/OcTree.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace laserbt::motion {
namespace {

bool overlaps(const Eigen::AlignedBox3d& a, const Eigen::AlignedBox3d& b) {
  return (a.min().array() <= b.max().array()).all() && (b.min().array() <= a.max().array()).all();
}

Eigen::AlignedBox3d segmentBounds(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double r) {
  const Eigen::Vector3d pad = Eigen::Vector3d::Constant(r);
  return Eigen::AlignedBox3d(a.cwiseMin(b) - pad, a.cwiseMax(b) + pad);
}

}  // namespace

double segmentBoxDistance(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                          const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, double* t_out) {
  // The squared distance is a convex piecewise quadratic in t whose pieces change where the
  // point crosses a face plane: minimise each piece in closed form.
  const Eigen::Vector3d d = b - a;
  double knots[8];
  int n = 0;
  knots[n++] = 0.0;
  for (int i = 0; i < 3; ++i) {
    if (d[i] == 0.0) continue;
    for (double plane : {lo[i], hi[i]}) {
      const double t = (plane - a[i]) / d[i];
      if (t > 0.0 && t < 1.0) knots[n++] = t;
    }
  }
  knots[n++] = 1.0;
  for (int i = 1; i < n; ++i) {  // insertion sort of at most 8 values
    for (int j = i; j > 0 && knots[j - 1] > knots[j]; --j) std::swap(knots[j - 1], knots[j]);
  }
  double best = std::numeric_limits<double>::infinity();
  double best_t = 0.0;
  for (int k = 0; k + 1 < n; ++k) {
    const double t0 = knots[k], t1 = knots[k + 1];
    const double tm = 0.5 * (t0 + t1);
    double A = 0.0, B = 0.0;
    for (int i = 0; i < 3; ++i) {
      const double p = a[i] + d[i] * tm;
      double target;
      if (p < lo[i]) {
        target = lo[i];
      } else if (p > hi[i]) {
        target = hi[i];
      } else {
        continue;
      }
      const double off = a[i] - target;  // (off + d t)^2
      A += d[i] * d[i];
      B += 2.0 * off * d[i];
    }
    double t = A > 0.0 ? std::clamp(-B / (2.0 * A), t0, t1) : t0;
    const Eigen::Vector3d p = a + d * t;
    const double dist2 = (p - p.cwiseMax(lo).cwiseMin(hi)).squaredNorm();
    if (dist2 < best) {
      best = dist2;
      best_t = t;
    }
  }
  if (t_out) *t_out = best_t;
  return std::sqrt(best);
}

double segmentSegmentDistance(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                              const Eigen::Vector3d& q0, const Eigen::Vector3d& q1, double* s_out,
                              double* t_out) {
  const Eigen::Vector3d d1 = p1 - p0, d2 = q1 - q0, r = p0 - q0;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  constexpr double kEps = 1e-18;
  double s = 0.0, t = 0.0;
  if (a <= kEps && e <= kEps) {
    s = t = 0.0;
  } else if (a <= kEps) {
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = d1.dot(r);
    if (e <= kEps) {
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = d1.dot(d2);
      const double denom = a * e - b * b;
      s = denom > kEps ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
      t = (b * s + f) / e;
      if (t < 0.0) {
        t = 0.0;
        s = std::clamp(-c / a, 0.0, 1.0);
      } else if (t > 1.0) {
        t = 1.0;
        s = std::clamp((b - c) / a, 0.0, 1.0);
      }
    }
  }
  if (s_out) *s_out = s;
  if (t_out) *t_out = t;
  return ((p0 + d1 * s) - (q0 + d2 * t)).norm();
}

CollisionWorld::CollisionWorld(const RobotModel& model, CollisionWorldParams params)
    : model_(model), params_(params) {
  if (params_.robot_padding < 0.0 || params_.box_padding < 0.0 || params_.octree_padding < 0.0) {
    throw std::invalid_argument("CollisionWorld: paddings must be >= 0, got robot " +
                                std::to_string(params_.robot_padding) + ", box " +
                                std::to_string(params_.box_padding) + ", octree " +
                                std::to_string(params_.octree_padding));
  }
  if (!(params_.grid_cell_size > 0.0)) {
    throw std::invalid_argument("CollisionWorld: grid_cell_size must be > 0, got " +
                                std::to_string(params_.grid_cell_size));
  }
  if (params_.gripper_position < 0.0) params_.gripper_position = model.gripperJoint().upper;
  const auto& caps = model_.collisionCapsules();
  for (std::size_t i = 0; i < caps.size(); ++i) {
    for (std::size_t j = i + 1; j < caps.size(); ++j) {
      if (caps[i].link != caps[j].link && !model_.collisionAllowed(caps[i].link, caps[j].link)) {
        self_pairs_.emplace_back(static_cast<int>(i), static_cast<int>(j));
      }
    }
  }
  segments_.resize(caps.size());
  buildGrid();
}

void CollisionWorld::addBox(const CollisionBox& box) {
  if (!(box.size.array() > 0.0).all()) {
    throw std::invalid_argument("CollisionWorld: box '" + box.name +
                                "' needs a positive size, got " + std::to_string(box.size.x()) +
                                " x " + std::to_string(box.size.y()) + " x " +
                                std::to_string(box.size.z()) + " m");
  }
  BoxShape shape;
  shape.X_BoxBase = box.X_BaseBox.inverse();
  shape.half = 0.5 * box.size + Eigen::Vector3d::Constant(params_.box_padding);
  shape.ignores.assign(model_.linkNames().size(), 0);
  for (const auto& name : box.ignored_links) {
    const int link = model_.linkIndex(name);
    if (link < 0) {
      throw std::invalid_argument("CollisionWorld: box '" + box.name + "' ignores unknown link '" +
                                  name + "'");
    }
    shape.ignores[link] = 1;
  }
  shape.bounds.setEmpty();
  for (int corner = 0; corner < 8; ++corner) {
    const Eigen::Vector3d c((corner & 1) ? shape.half.x() : -shape.half.x(),
                            (corner & 2) ? shape.half.y() : -shape.half.y(),
                            (corner & 4) ? shape.half.z() : -shape.half.z());
    shape.bounds.extend(box.X_BaseBox * c);
  }
  boxes_.push_back(box);
  box_shapes_.push_back(std::move(shape));
}

void CollisionWorld::clearBoxes() {
  boxes_.clear();
  box_shapes_.clear();
}

void CollisionWorld::setOccupancy(const octomap::OcTree& tree) {
  std::vector<Eigen::AlignedBox3d> voxels;
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    if (!tree.isNodeOccupied(*it)) continue;
    const octomap::point3d c = it.getCoordinate();
    const double h = 0.5 * it.getSize();
    const Eigen::Vector3d centre(c.x(), c.y(), c.z());
    voxels.emplace_back(centre - Eigen::Vector3d::Constant(h),
                        centre + Eigen::Vector3d::Constant(h));
  }
  setOccupiedVoxels(voxels);
}

void CollisionWorld::setOccupiedVoxels(const std::vector<Eigen::AlignedBox3d>& voxels) {
  voxels_.clear();
  voxels_.reserve(voxels.size());
  const Eigen::Vector3d pad = Eigen::Vector3d::Constant(params_.octree_padding);
  for (const auto& v : voxels) voxels_.emplace_back(v.min() - pad, v.max() + pad);
  buildGrid();
}

void CollisionWorld::buildGrid() {
  grid_start_.assign(1, 0);
  grid_items_.clear();
  grid_dims_.setZero();
  if (voxels_.empty()) return;
  Eigen::AlignedBox3d all;
  all.setEmpty();
  for (const auto& v : voxels_) all.extend(v);
  double cell = params_.grid_cell_size;
  Eigen::Vector3d extent = all.sizes();
  // Keep the grid to a few million cells even for a sparse, wide map.
  while ((extent / cell).array().ceil().prod() > 4e6) cell *= 2.0;
  params_.grid_cell_size = cell;
  grid_origin_ = all.min();
  for (int i = 0; i < 3; ++i)
    grid_dims_[i] = std::max(1, static_cast<int>(std::ceil(extent[i] / cell)));
  const std::size_t cells = static_cast<std::size_t>(grid_dims_.prod());
  std::vector<std::uint32_t> count(cells + 1, 0);
  auto cellRange = [&](const Eigen::AlignedBox3d& b, Eigen::Vector3i& lo, Eigen::Vector3i& hi) {
    for (int i = 0; i < 3; ++i) {
      lo[i] = std::clamp(static_cast<int>(std::floor((b.min()[i] - grid_origin_[i]) / cell)), 0,
                         grid_dims_[i] - 1);
      hi[i] = std::clamp(static_cast<int>(std::floor((b.max()[i] - grid_origin_[i]) / cell)), 0,
                         grid_dims_[i] - 1);
    }
  };
  auto index = [&](int x, int y, int z) {
    return (static_cast<std::size_t>(z) * grid_dims_[1] + y) * grid_dims_[0] + x;
  };
  Eigen::Vector3i lo, hi;
  for (const auto& v : voxels_) {
    cellRange(v, lo, hi);
    for (int z = lo.z(); z <= hi.z(); ++z)
      for (int y = lo.y(); y <= hi.y(); ++y)
        for (int x = lo.x(); x <= hi.x(); ++x) ++count[index(x, y, z) + 1];
  }
  for (std::size_t c = 0; c < cells; ++c) count[c + 1] += count[c];
  grid_start_ = count;
  grid_items_.resize(count[cells]);
  std::vector<std::uint32_t> fill(count.begin(), count.end() - 1);
  for (std::size_t i = 0; i < voxels_.size(); ++i) {
    cellRange(voxels_[i], lo, hi);
    for (int z = lo.z(); z <= hi.z(); ++z)
      for (int y = lo.y(); y <= hi.y(); ++y)
        for (int x = lo.x(); x <= hi.x(); ++x)
          grid_items_[fill[index(x, y, z)]++] = static_cast<std::uint32_t>(i);
  }
}

void CollisionWorld::placeCapsules(const JointVector& q) const {
  model_.linkPoses(q, params_.gripper_position, poses_);
  const auto& caps = model_.collisionCapsules();
  for (std::size_t i = 0; i < caps.size(); ++i) {
    Segment& s = segments_[i];
    const Eigen::Isometry3d& X = poses_[caps[i].link];
    s.a = X * caps[i].a;
    s.b = X * caps[i].b;
    s.radius = caps[i].radius;
    s.link = caps[i].link;
    s.bounds = segmentBounds(s.a, s.b, s.radius + params_.robot_padding);
  }
}

bool CollisionWorld::firstHit(CollisionReport* report) const {
  const double cell = params_.grid_cell_size;
  for (const Segment& s : segments_) {
    const double r = s.radius + params_.robot_padding;
    for (std::size_t bi = 0; bi < box_shapes_.size(); ++bi) {
      const BoxShape& box = box_shapes_[bi];
      if (box.ignores[s.link] || !overlaps(s.bounds, box.bounds)) continue;
      if (segmentBoxDistance(box.X_BoxBase * s.a, box.X_BoxBase * s.b, -box.half, box.half) <= r) {
        if (report) *report = {true, model_.linkNames()[s.link], boxes_[bi].name};
        return true;
      }
    }
    if (!voxels_.empty()) {
      Eigen::Vector3i lo, hi;
      bool outside = false;
      for (int i = 0; i < 3; ++i) {
        const int l = static_cast<int>(std::floor((s.bounds.min()[i] - grid_origin_[i]) / cell));
        const int h = static_cast<int>(std::floor((s.bounds.max()[i] - grid_origin_[i]) / cell));
        if (h < 0 || l >= grid_dims_[i]) outside = true;
        lo[i] = std::max(l, 0);
        hi[i] = std::min(h, grid_dims_[i] - 1);
      }
      if (!outside) {
        for (int z = lo.z(); z <= hi.z(); ++z) {
          for (int y = lo.y(); y <= hi.y(); ++y) {
            const std::size_t row =
                (static_cast<std::size_t>(z) * grid_dims_[1] + y) * grid_dims_[0];
            for (std::size_t c = row + lo.x(); c <= row + hi.x(); ++c) {
              for (std::uint32_t k = grid_start_[c]; k < grid_start_[c + 1]; ++k) {
                const Eigen::AlignedBox3d& v = voxels_[grid_items_[k]];
                if (!overlaps(s.bounds, v)) continue;
                if (segmentBoxDistance(s.a, s.b, v.min(), v.max()) <= r) {
                  if (report) *report = {true, model_.linkNames()[s.link], "occupancy map"};
                  return true;
                }
              }
            }
          }
        }
      }
    }
  }
  if (params_.self_collision) {
    for (const auto& [i, j] : self_pairs_) {
      const Segment& a = segments_[i];
      const Segment& b = segments_[j];
      if (segmentSegmentDistance(a.a, a.b, b.a, b.b) <= a.radius + b.radius) {
        if (report) *report = {true, model_.linkNames()[a.link], model_.linkNames()[b.link]};
        return true;
      }
    }
  }
  return false;
}

bool CollisionWorld::inCollision(const JointVector& q) const {
  ++checks_;
  placeCapsules(q);
  return firstHit(nullptr);
}

CollisionReport CollisionWorld::check(const JointVector& q) const {
  ++checks_;
  placeCapsules(q);
  CollisionReport report;
  firstHit(&report);
  return report;
}

std::string CollisionWorld::describeCollision(const JointVector& q) const {
  const CollisionReport report = check(q);
  return report.collision ? report.robot_link + " touches " + report.obstacle : std::string();
}

double CollisionWorld::distance(const JointVector& q, double max_distance,
                                DistanceResult* nearest) const {
  placeCapsules(q);
  double best = max_distance;
  DistanceResult result;
  result.distance = max_distance;
  const double cell = params_.grid_cell_size;
  // on_axis: nearest point on the robot segment; other: nearest point on the other shape's
  // core (box surface, or the other segment), other_radius its inflation.
  auto consider = [&](double d, const Segment& s, double robot_radius,
                      const Eigen::Vector3d& on_axis, const Eigen::Vector3d& other, int other_link,
                      double other_radius) {
    if (d >= best) return;
    best = d;
    Eigen::Vector3d n = on_axis - other;
    const double len = n.norm();
    n = len > 1e-12 ? Eigen::Vector3d(n / len) : Eigen::Vector3d::UnitZ();
    result.distance = d;
    result.robot_link = s.link;
    result.robot_point = on_axis - n * robot_radius;
    result.other_link = other_link;
    result.other_point = other + n * other_radius;
  };
  for (const Segment& s : segments_) {
    const double r = s.radius + params_.robot_padding;
    for (const BoxShape& box : box_shapes_) {
      if (box.ignores[s.link]) continue;
      Eigen::AlignedBox3d reach = box.bounds;
      reach.min().array() -= best;
      reach.max().array() += best;
      if (!overlaps(s.bounds, reach)) continue;
      const Eigen::Vector3d a = box.X_BoxBase * s.a, b = box.X_BoxBase * s.b;
      double t = 0.0;
      const double d = segmentBoxDistance(a, b, -box.half, box.half, &t) - r;
      if (d < best) {
        const Eigen::Vector3d p_box = a + (b - a) * t;
        const Eigen::Isometry3d X_BaseBox = box.X_BoxBase.inverse();
        consider(d, s, r, X_BaseBox * p_box,
                 X_BaseBox * p_box.cwiseMax(-box.half).cwiseMin(box.half), -1, 0.0);
      }
    }
    if (!voxels_.empty()) {
      Eigen::Vector3i lo, hi;
      bool outside = false;
      for (int i = 0; i < 3; ++i) {
        const int l =
            static_cast<int>(std::floor((s.bounds.min()[i] - best - grid_origin_[i]) / cell));
        const int h =
            static_cast<int>(std::floor((s.bounds.max()[i] + best - grid_origin_[i]) / cell));
        if (h < 0 || l >= grid_dims_[i]) outside = true;
        lo[i] = std::max(l, 0);
        hi[i] = std::min(h, grid_dims_[i] - 1);
      }
      for (int z = lo.z(); !outside && z <= hi.z(); ++z) {
        for (int y = lo.y(); y <= hi.y(); ++y) {
          const std::size_t row = (static_cast<std::size_t>(z) * grid_dims_[1] + y) * grid_dims_[0];
          for (std::size_t c = row + lo.x(); c <= row + hi.x(); ++c) {
            for (std::uint32_t k = grid_start_[c]; k < grid_start_[c + 1]; ++k) {
              const Eigen::AlignedBox3d& v = voxels_[grid_items_[k]];
              if (v.exteriorDistance(s.bounds) >= best) continue;
              double t = 0.0;
              const double d = segmentBoxDistance(s.a, s.b, v.min(), v.max(), &t) - r;
              if (d < best) {
                const Eigen::Vector3d p = s.a + (s.b - s.a) * t;
                consider(d, s, r, p, p.cwiseMax(v.min()).cwiseMin(v.max()), -1, 0.0);
              }
            }
          }
        }
      }
    }
  }
  if (params_.self_collision) {
    for (const auto& [i, j] : self_pairs_) {
      const Segment& a = segments_[i];
      const Segment& b = segments_[j];
      double s = 0.0, t = 0.0;
      const double d = segmentSegmentDistance(a.a, a.b, b.a, b.b, &s, &t) - a.radius - b.radius;
      if (d < best) {
        consider(d, a, a.radius, a.a + (a.b - a.a) * s, b.a + (b.b - b.a) * t, b.link, b.radius);
      }
    }
  }
  if (nearest) *nearest = result;
  return best;
}

bool CollisionWorld::pointInObstacle(const Eigen::Vector3d& p) const {
  for (const BoxShape& box : box_shapes_) {
    const Eigen::Vector3d local = box.X_BoxBase * p;
    if ((local.cwiseAbs().array() <= box.half.array()).all()) return true;
  }
  for (const auto& v : voxels_) {
    if (v.contains(p)) return true;
  }
  return false;
}

}  // namespace laserbt::motion
