#include "perception/cloud_filters.h"

#include <pcl/filters/crop_box.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace laserbt::perception {

namespace {

std::string vec(const Eigen::Vector3d& v) {
  return "(" + std::to_string(v.x()) + ", " + std::to_string(v.y()) + ", " + std::to_string(v.z()) +
         ")";
}

}  // namespace

bool insideShape(const LinkShape& shape, const Eigen::Vector3d& p_base, double padding) {
  const Eigen::Vector3d p = shape.X_BaseShape.inverse() * p_base;
  switch (shape.type) {
    case LinkShape::Type::kSphere:
      return p.norm() <= shape.dims.x() + padding;
    case LinkShape::Type::kBox:
      return std::abs(p.x()) <= 0.5 * shape.dims.x() + padding &&
             std::abs(p.y()) <= 0.5 * shape.dims.y() + padding &&
             std::abs(p.z()) <= 0.5 * shape.dims.z() + padding;
    case LinkShape::Type::kCylinder:
      return std::hypot(p.x(), p.y()) <= shape.dims.x() + padding &&
             std::abs(p.z()) <= 0.5 * shape.dims.y() + padding;
    case LinkShape::Type::kCapsule: {
      const double half = 0.5 * shape.dims.y();
      const double z = std::clamp(p.z(), -half, half);
      return (p - Eigen::Vector3d(0.0, 0.0, z)).norm() <= shape.dims.x() + padding;
    }
  }
  return false;
}

bool depthToPoints(const drivers::DepthImage& depth, const drivers::CameraIntrinsics& K,
                   const Eigen::Isometry3d& X_BaseCamera, int pixel_stride, double min_depth_m,
                   double max_depth_m, Points& out) {
  out.clear();
  if (depth.width <= 0 || depth.height <= 0 || depth.width != K.width || depth.height != K.height ||
      depth.mm.size() != static_cast<std::size_t>(depth.width) * depth.height || !(K.fx > 0.0) ||
      !(K.fy > 0.0)) {
    return false;
  }
  const int stride = std::max(1, pixel_stride);
  const Eigen::Matrix3f R = X_BaseCamera.rotation().cast<float>();
  const Eigen::Vector3f t = X_BaseCamera.translation().cast<float>();
  const float inv_fx = static_cast<float>(1.0 / K.fx);
  const float inv_fy = static_cast<float>(1.0 / K.fy);
  const auto min_mm = static_cast<std::uint16_t>(std::clamp(min_depth_m * 1000.0, 1.0, 65535.0));
  const auto max_mm = static_cast<std::uint16_t>(std::clamp(max_depth_m * 1000.0, 1.0, 65535.0));
  out.reserve(static_cast<std::size_t>(depth.width / stride + 1) * (depth.height / stride + 1));
  for (int v = 0; v < depth.height; v += stride) {
    const std::uint16_t* row = depth.mm.data() + static_cast<std::size_t>(v) * depth.width;
    const float y_n = (static_cast<float>(v) - static_cast<float>(K.cy)) * inv_fy;
    for (int u = 0; u < depth.width; u += stride) {
      const std::uint16_t d = row[u];
      if (d < min_mm || d > max_mm) continue;
      const float z = static_cast<float>(d) * 0.001f;
      const Eigen::Vector3f pc((static_cast<float>(u) - static_cast<float>(K.cx)) * inv_fx * z,
                               y_n * z, z);
      out.push_back(R * pc + t);
    }
  }
  return true;
}

struct CloudFilter::Impl {
  pcl::PointCloud<pcl::PointXYZ>::Ptr cropped{new pcl::PointCloud<pcl::PointXYZ>};
  pcl::PointCloud<pcl::PointXYZ>::Ptr kept{new pcl::PointCloud<pcl::PointXYZ>};
  pcl::PointCloud<pcl::PointXYZ> voxels;
  pcl::PointCloud<pcl::PointXYZ>::Ptr input{new pcl::PointCloud<pcl::PointXYZ>};
  pcl::CropBox<pcl::PointXYZ> crop;
  pcl::VoxelGrid<pcl::PointXYZ> grid;
  Points scratch;
};

CloudFilter::CloudFilter(const CloudFilterParams& params)
    : params_(params), impl_(std::make_unique<Impl>()) {
  if (!(params.crop_min.array() < params.crop_max.array()).all()) {
    throw std::invalid_argument("CloudFilter: crop_min " + vec(params.crop_min) +
                                " must be below crop_max " + vec(params.crop_max));
  }
  if (!(params.self_padding_m >= 0.0)) {
    throw std::invalid_argument("CloudFilter: self_padding_m must be >= 0, got " +
                                std::to_string(params.self_padding_m));
  }
  if (params.pixel_stride < 1) {
    throw std::invalid_argument("CloudFilter: pixel_stride must be >= 1, got " +
                                std::to_string(params.pixel_stride));
  }
  impl_->crop.setMin(
      Eigen::Vector4f(params.crop_min.x(), params.crop_min.y(), params.crop_min.z(), 1.0f));
  impl_->crop.setMax(
      Eigen::Vector4f(params.crop_max.x(), params.crop_max.y(), params.crop_max.z(), 1.0f));
  if (params.voxel_size_m > 0.0) {
    const auto leaf = static_cast<float>(params.voxel_size_m);
    impl_->grid.setLeafSize(leaf, leaf, leaf);
  }
}

CloudFilter::~CloudFilter() = default;
CloudFilter::CloudFilter(CloudFilter&&) noexcept = default;
CloudFilter& CloudFilter::operator=(CloudFilter&&) noexcept = default;

CloudFilterStats CloudFilter::filter(const Points& in, const std::vector<LinkShape>& robot,
                                     Points& out) {
  CloudFilterStats stats;
  stats.input = static_cast<int>(in.size());
  Impl& m = *impl_;
  m.input->resize(in.size());
  for (std::size_t i = 0; i < in.size(); ++i) {
    (*m.input)[i].getVector3fMap() = in[i];
  }
  m.crop.setInputCloud(m.input);
  m.crop.filter(*m.cropped);
  stats.after_crop = static_cast<int>(m.cropped->size());

  // Self filter: a point inside any padded link shape is the robot seeing itself. First a cheap
  // bounding-sphere test per shape, then the exact one.
  m.kept->clear();
  m.kept->reserve(m.cropped->size());
  struct Bound {
    Eigen::Vector3f center;
    float radius2;
  };
  std::vector<Bound> bounds;
  bounds.reserve(robot.size());
  for (const LinkShape& s : robot) {
    double r = 0.0;
    switch (s.type) {
      case LinkShape::Type::kSphere:
        r = s.dims.x();
        break;
      case LinkShape::Type::kBox:
        r = 0.5 * s.dims.norm();
        break;
      case LinkShape::Type::kCylinder:
      case LinkShape::Type::kCapsule:
        r = std::hypot(s.dims.x(), 0.5 * s.dims.y()) + s.dims.x();
        break;
    }
    r += params_.self_padding_m;
    bounds.push_back({s.X_BaseShape.translation().cast<float>(), static_cast<float>(r * r)});
  }
  for (const pcl::PointXYZ& p : *m.cropped) {
    const Eigen::Vector3f q = p.getVector3fMap();
    bool robot_point = false;
    for (std::size_t k = 0; k < robot.size() && !robot_point; ++k) {
      if ((q - bounds[k].center).squaredNorm() > bounds[k].radius2) continue;
      robot_point = insideShape(robot[k], q.cast<double>(), params_.self_padding_m);
    }
    if (!robot_point) m.kept->push_back(p);
  }
  stats.after_self = static_cast<int>(m.kept->size());

  out.clear();
  if (params_.voxel_size_m > 0.0 && !m.kept->empty()) {
    m.grid.setInputCloud(m.kept);
    m.grid.filter(m.voxels);
    out.reserve(m.voxels.size());
    for (const pcl::PointXYZ& p : m.voxels) out.push_back(p.getVector3fMap());
  } else {
    out.reserve(m.kept->size());
    for (const pcl::PointXYZ& p : *m.kept) out.push_back(p.getVector3fMap());
  }
  stats.output = static_cast<int>(out.size());
  return stats;
}

bool CloudFilter::filterDepth(const drivers::DepthImage& depth, const drivers::CameraIntrinsics& K,
                              const Eigen::Isometry3d& X_BaseCamera,
                              const std::vector<LinkShape>& robot, Points& out,
                              CloudFilterStats* stats) {
  if (!depthToPoints(depth, K, X_BaseCamera, params_.pixel_stride, params_.min_depth_m,
                     params_.max_depth_m, impl_->scratch)) {
    out.clear();
    if (stats != nullptr) *stats = CloudFilterStats{};
    return false;
  }
  const CloudFilterStats s = filter(impl_->scratch, robot, out);
  if (stats != nullptr) *stats = s;
  return true;
}

}  // namespace laserbt::perception
