// `laserbt calibrate --image PNG --marker-pose X,Y,Z,ROLL,PITCH,YAW [--marker-side M]
//   [--marker-id N] [--dictionary D] [--intrinsics FX,FY,CX,CY] [--out FILE] [--json]`:
// the camera pose in base_link from one image of an ArUco marker at a known pose on the table.
// Prints the pose and writes the <calibration> config (format: perception/aruco_calibration.h).

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "apps/commands.h"
#include "perception/aruco_calibration.h"

namespace laserbt::apps {

namespace {

struct CalibrateArgs {
  std::string image;
  std::vector<double> marker_pose;  // x y z [m], roll pitch yaw [rad] in base_link
  double marker_side = 0.1;
  int marker_id = 0;
  int dictionary = 0;
  std::vector<double> intrinsics;  // fx fy cx cy [px]; default D435 640x480
  std::string out = "calibration.xml";
  bool json = false;
};

// What the image showed instead of the wanted marker, for the error message.
std::string seenMarkers(const std::vector<int>& ids, int dictionary) {
  if (ids.empty()) {
    return "it shows no marker of that dictionary (check --dictionary, the light, and that the "
           "whole marker with its white border is in view)";
  }
  std::ostringstream s;
  s << "it shows " << (ids.size() == 1 ? "marker" : "markers");
  for (std::size_t i = 0; i < ids.size(); ++i) s << (i == 0 ? " " : ", ") << ids[i];
  s << " of dictionary " << dictionary << " (check --marker-id)";
  return s.str();
}

int calibrate(const CalibrateArgs& a) {
  const cv::Mat bgr = cv::imread(a.image, cv::IMREAD_COLOR);
  if (bgr.empty()) {
    std::cerr << "laserbt calibrate: error: cannot read image '" << a.image << "'\n";
    return 2;
  }
  drivers::ColorImage image{bgr.cols, bgr.rows, {}};
  image.bgr.assign(bgr.data, bgr.data + bgr.total() * 3);
  drivers::CameraIntrinsics K;
  K.width = bgr.cols;
  K.height = bgr.rows;
  if (!a.intrinsics.empty()) {
    K.fx = a.intrinsics[0];
    K.fy = a.intrinsics[1];
    K.cx = a.intrinsics[2];
    K.cy = a.intrinsics[3];
  } else if (bgr.cols != 640 || bgr.rows != 480) {
    std::cerr << "laserbt calibrate: error: image is " << bgr.cols << "x" << bgr.rows
              << "; the default intrinsics are for 640x480, pass --intrinsics\n";
    return 2;
  }
  perception::MarkerSpec marker;
  marker.dictionary = a.dictionary;
  marker.id = a.marker_id;
  marker.side_m = a.marker_side;
  const auto& p = a.marker_pose;
  marker.X_BaseMarker = Eigen::Translation3d(p[0], p[1], p[2]) *
                        Eigen::AngleAxisd(p[5], Eigen::Vector3d::UnitZ()) *
                        Eigen::AngleAxisd(p[4], Eigen::Vector3d::UnitY()) *
                        Eigen::AngleAxisd(p[3], Eigen::Vector3d::UnitX());
  perception::CalibrationResult r;
  try {
    r = perception::calibrateFromMarker(image, K, marker);
  } catch (const std::invalid_argument& e) {
    std::cerr << "laserbt calibrate: error: " << e.what() << "\n";
    return 2;
  }
  if (r.status == perception::CalibrationStatus::kMarkerNotFound) {
    std::cerr << "laserbt calibrate: error: " << a.image << ": marker " << a.marker_id
              << " of dictionary " << a.dictionary << " is not in the image; "
              << seenMarkers(r.ids_seen, a.dictionary) << "\n";
    return 1;
  }
  if (r.status != perception::CalibrationStatus::kOk) {
    std::cerr << "laserbt calibrate: error: " << a.image << ": marker " << a.marker_id
              << " was found but its pose could not be solved (a marker seen nearly edge-on or "
                 "too small in the image)\n";
    return 1;
  }
  const Eigen::Vector3d t = r.X_BaseCamera.translation();
  const Eigen::Quaterniond q(r.X_BaseCamera.rotation());
  std::cout << "X_BaseCamera: position [m] " << t.transpose() << ", quaternion (w x y z) " << q.w()
            << " " << q.x() << " " << q.y() << " " << q.z() << "\n"
            << "reprojection error " << r.reprojection_error_px << " px (corners); refined on "
            << r.edge_points << " cell-edge points, RMS " << r.edge_rms_px << " px\n";
  if (!perception::writeCalibration(a.out, r.X_BaseCamera, &marker, r.reprojection_error_px)) {
    std::cerr << "laserbt calibrate: error: cannot write '" << a.out << "'\n";
    return 2;
  }
  std::cout << "wrote " << a.out << "\n";
  if (a.json) {
    nlohmann::json j;
    j["position"] = {t.x(), t.y(), t.z()};
    j["quaternion_wxyz"] = {q.w(), q.x(), q.y(), q.z()};
    j["reprojection_error_px"] = r.reprojection_error_px;
    j["edge_points"] = r.edge_points;
    j["edge_rms_px"] = r.edge_rms_px;
    j["out"] = a.out;
    std::cout << j.dump() << "\n";
  }
  return 0;
}

}  // namespace

void addCalibrateCommand(CLI::App& app, CommandResult& result) {
  auto* cmd =
      app.add_subcommand("calibrate", "Camera pose in base_link from an ArUco marker image");
  auto a = std::make_shared<CalibrateArgs>();
  cmd->add_option("--image", a->image, "Colour image showing the marker")->required();
  cmd->add_option("--marker-pose", a->marker_pose,
                  "Marker pose in base_link: x,y,z [m],roll,pitch,yaw [rad]")
      ->required()
      ->expected(6)
      ->delimiter(',');
  cmd->add_option("--marker-side", a->marker_side, "Side of the black square [m] (0.1)");
  cmd->add_option("--marker-id", a->marker_id, "Marker id (0)");
  cmd->add_option("--dictionary", a->dictionary, "cv::aruco predefined dictionary (0 = 4x4_50)");
  cmd->add_option("--intrinsics", a->intrinsics, "fx,fy,cx,cy [px] (default: D435 at 640x480)")
      ->expected(4)
      ->delimiter(',');
  cmd->add_option("--out", a->out, "Calibration file to write (calibration.xml)");
  cmd->add_flag("--json", a->json, "End with one JSON object on the last line");
  cmd->callback([a, &result] { result.exit_code = calibrate(*a); });
}

}  // namespace laserbt::apps
