#pragma once
// Point-cloud filters for the occupancy map: organized depth image -> points in base_link ->
// crop to the workspace box -> remove the robot's own body -> voxel downsample.
// PCL does the cropping and voxel grid inside; the interface is plain Eigen.

#include <Eigen/Geometry>

#include <memory>
#include <vector>

#include "drivers/types.h"

namespace laserbt::perception {

/// Points [m] in one frame (base_link unless said otherwise).
using Points = std::vector<Eigen::Vector3f>;

/// A collision shape of one robot link, posed in base_link (plain data, not a motion type).
struct LinkShape {
  enum class Type { kSphere, kBox, kCylinder, kCapsule };
  Type type = Type::kSphere;
  Eigen::Isometry3d X_BaseShape = Eigen::Isometry3d::Identity();  ///< shape frame in base_link
  /// Sphere: (radius, -, -); box: full sizes (x, y, z); cylinder: (radius, length along z, -),
  /// centred; capsule: (radius, segment length along z, -), centred [m].
  Eigen::Vector3d dims{0.05, 0.0, 0.0};
};

struct CloudFilterParams {
  /// Workspace box in base_link [m]; points outside are dropped. Default: the table and the
  /// space above it up to 0.6 m, with 2 cm below the table top kept out (the table itself is a
  /// known static box for the planner).
  Eigen::Vector3d crop_min{-0.1, -0.7, 0.01};
  Eigen::Vector3d crop_max{0.9, 0.7, 0.6};
  double self_padding_m = 0.03;  ///< robot shapes are inflated by this before removal [m]
  double voxel_size_m = 0.02;    ///< voxel grid leaf size [m]; <= 0 disables downsampling
  /// Use every pixel_stride-th depth pixel in each direction (1 = all) when converting a
  /// depth image: the voxel grid would merge neighbours anyway.
  int pixel_stride = 2;
  double min_depth_m = 0.1;  ///< [m]
  double max_depth_m = 3.0;  ///< [m]
};

/// Statistics of one filter run (points after each stage).
struct CloudFilterStats {
  int input = 0;
  int after_crop = 0;
  int after_self = 0;
  int output = 0;
};

/// Converts depth pixels to base_link points. Returns false (and clears `out`) when the depth
/// image does not match the intrinsics (unorganized or wrong size).
bool depthToPoints(const drivers::DepthImage& depth, const drivers::CameraIntrinsics& K,
                   const Eigen::Isometry3d& X_BaseCamera, int pixel_stride, double min_depth_m,
                   double max_depth_m, Points& out);

/// The filter cascade. Keeps scratch buffers between calls.
class CloudFilter {
 public:
  /// Throws std::invalid_argument for crop_min not below crop_max, negative padding or
  /// pixel_stride < 1.
  explicit CloudFilter(const CloudFilterParams& params = {});
  ~CloudFilter();
  CloudFilter(CloudFilter&&) noexcept;
  CloudFilter& operator=(CloudFilter&&) noexcept;

  /// Filters points already in base_link. `out` may not alias `in`.
  CloudFilterStats filter(const Points& in, const std::vector<LinkShape>& robot, Points& out);
  /// Depth image -> base_link points -> filter. Returns false on a mismatched depth image.
  bool filterDepth(const drivers::DepthImage& depth, const drivers::CameraIntrinsics& K,
                   const Eigen::Isometry3d& X_BaseCamera, const std::vector<LinkShape>& robot,
                   Points& out, CloudFilterStats* stats = nullptr);

  const CloudFilterParams& params() const { return params_; }

 private:
  struct Impl;
  CloudFilterParams params_;
  std::unique_ptr<Impl> impl_;
};

/// True when `p` [m, base_link] is inside `shape` inflated by `padding` [m].
bool insideShape(const LinkShape& shape, const Eigen::Vector3d& p, double padding);

}  // namespace laserbt::perception
