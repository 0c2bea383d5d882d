#pragma once
// Camera-to-robot calibration from one image of an ArUco marker at a known pose on the table.
//
// Config format written by writeCalibration() and read by loadCalibration() (and the daemon):
//   <?xml version="1.0"?>
//   <calibration>
//     <!-- pose of the camera optical frame (x right, y down, z forward) in base_link -->
//     <camera_pose parent="base_link" child="camera_optical"
//                  x="0.4" y="-0.9" z="0.9" qw="..." qx="..." qy="..." qz="..."/>
//     <marker dictionary="0" id="0" side="0.1" reprojection_error_px="0.12"/>   (optional)
//   </calibration>
// Positions in metres, orientation as a unit quaternion (normalised on load).

#include <Eigen/Geometry>

#include <stdexcept>
#include <string>
#include <vector>

#include "drivers/types.h"

namespace laserbt::perception {

/// The marker on the table.
struct MarkerSpec {
  int dictionary = 0;   ///< cv::aruco predefined dictionary id (0 = DICT_4X4_50)
  int id = 0;           ///< marker id in that dictionary
  double side_m = 0.1;  ///< side of the black square [m]
  /// Pose of the marker frame in base_link (OpenCV's marker frame: origin at the centre, z out of
  /// the printed face, x to the marker image's right, y to its top).
  Eigen::Isometry3d X_BaseMarker = Eigen::Isometry3d::Identity();
};

enum class CalibrationStatus {
  kOk,
  kInvalidImage,    ///< empty or malformed image buffer
  kMarkerNotFound,  ///< no marker with the wanted id in the image
  kPoseFailed,      ///< the pose could not be solved
};

struct CalibrationResult {
  CalibrationStatus status = CalibrationStatus::kMarkerNotFound;
  Eigen::Isometry3d X_BaseCamera = Eigen::Isometry3d::Identity();    ///< camera in base_link
  Eigen::Isometry3d X_CameraMarker = Eigen::Isometry3d::Identity();  ///< marker in camera
  /// RMS distance [px] between the detected corners and the corners projected with the
  /// final pose.
  double reprojection_error_px = 0.0;
  /// Cell-boundary points the pose was refined on (0: refinement not used, corner pose kept).
  int edge_points = 0;
  double edge_rms_px = 0.0;  ///< RMS point-to-line distance of those points [px]
  std::vector<int> ids_seen;  ///< ids of the dictionary's markers found, any id, in image order
};

/// Finds the marker (sub-pixel corners) and solves its pose from the 4 corners (IPPE for
/// squares, then Levenberg-Marquardt). Four corners pin the marker's tilt poorly (a tenth of a
/// pixel there is millimetres of camera position at 1 m), so the pose is then refined on the
/// marker's many black/white cell boundaries, whose 3D lines are known from the decoded bits:
/// each boundary is sampled in its middle, the grey profile across it gives the sub-pixel edge
/// (crossing of the level midway between the dark and light side), and Gauss-Newton with Huber
/// weights minimises the point-to-projected-line distances; measuring and solving are repeated
/// three times. The refined pose is kept when at least 24 edge points were measured and it
/// puts every corner within 2 px of the detected one; otherwise the corner pose stays
/// (edge_points = 0). Finally X_BaseCamera = X_BaseMarker * X_CameraMarker^-1. Pixel centres
/// are at integer coordinates; no lens distortion (rectified colour, as the D435 gives).
/// Never throws for image content; throws std::invalid_argument for an unknown dictionary or a
/// non-positive side.
CalibrationResult calibrateFromMarker(const drivers::ColorImage& image,
                                      const drivers::CameraIntrinsics& K, const MarkerSpec& marker);

/// Camera poses estimated from several frames of one still camera and marker, made one.
struct CombinedPose {
  Eigen::Isometry3d X_BaseCamera = Eigen::Isometry3d::Identity();
  int used = 0;      ///< poses averaged
  int rejected = 0;  ///< poses farther than the outlier distance from the median position
  double position_spread_m = 0.0;  ///< largest distance of a used pose from the result [m]
  double angle_spread_deg = 0.0;   ///< largest rotation of a used pose from the result [deg]
};

/// The mean of `poses` (camera in base_link) after leaving out those whose position lies more
/// than `outlier_m` from the per-axis median of the positions (a frame whose marker corners
/// were misread); the rotation is the normalised mean of the quaternions, each taken on the
/// side of the first. Throws std::invalid_argument for no poses or a non-positive outlier_m.
CombinedPose combineCameraPoses(const std::vector<Eigen::Isometry3d>& poses, double outlier_m);

/// A stored calibration.
struct Calibration {
  Eigen::Isometry3d X_BaseCamera = Eigen::Isometry3d::Identity();
};

/// Writes the config above; false on I/O failure.
bool writeCalibration(const std::string& path, const Eigen::Isometry3d& X_BaseCamera,
                      const MarkerSpec* marker = nullptr, double reprojection_error_px = 0.0);
/// Reads it. Throws std::runtime_error "FILE:LINE: error: message" on a malformed file.
Calibration loadCalibration(const std::string& path);

}  // namespace laserbt::perception
