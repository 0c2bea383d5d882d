// `laserbt calibrate (--image PNG | --recording DIR [--frames N]) --marker-pose
//   X,Y,Z,ROLL,PITCH,YAW [--marker-side M] [--marker-id N] [--dictionary D]
//   [--intrinsics FX,FY,CX,CY] [--out FILE] [--json]`:
// the camera pose in base_link from images of an ArUco marker at a known pose on the table.
// Prints the pose and writes the <calibration> config (format: perception/aruco_calibration.h).
// From a recording (drivers/README.md, "Recording format"; the daemon's <record>) each frame
// is solved with the intrinsics its camera recorded, and the poses of up to N frames are
// averaged, leaving out frames more than 1 cm from the others; their spread says how well the
// frames agree.

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <memory>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "apps/commands.h"
#include "drivers/recording.h"
#include "perception/aruco_calibration.h"

namespace laserbt::apps {

namespace {

struct CalibrateArgs {
  std::string image;
  std::string recording;
  int frames = 30;
  std::vector<double> marker_pose;  // x y z [m], roll pitch yaw [rad] in base_link
  double marker_side = 0.1;
  int marker_id = 0;
  int dictionary = 0;
  std::vector<double> intrinsics;  // fx fy cx cy [px]; default D435 640x480
  std::string out = "calibration.xml";
  bool json = false;
};

// Frames whose pose lies farther than this from the median of the frames' poses are left out.
constexpr double kOutlierM = 0.01;
// Spreads beyond these say that the frames disagree more than a still camera's should.
constexpr double kSpreadWarnM = 0.005;
constexpr double kSpreadWarnDeg = 0.5;

// What the images showed instead of the wanted marker, for the error message.
std::string seenMarkers(const std::set<int>& ids, int dictionary) {
  if (ids.empty()) {
    return "it shows no marker of that dictionary (check --dictionary, the light, and that the "
           "whole marker with its white border is in view)";
  }
  std::ostringstream s;
  s << "it shows " << (ids.size() == 1 ? "marker" : "markers");
  bool first = true;
  for (const int id : ids) {
    s << (first ? " " : ", ") << id;
    first = false;
  }
  s << " of dictionary " << dictionary << " (check --marker-id)";
  return s.str();
}

// One image to solve: the colour picture and its intrinsics.
struct View {
  drivers::ColorImage image;
  drivers::CameraIntrinsics K;
};

// The image of --image, or nothing after an error message (exit code in `code`).
std::optional<View> imageView(const CalibrateArgs& a, int& code) {
  code = 2;
  const cv::Mat bgr = cv::imread(a.image, cv::IMREAD_COLOR);
  if (bgr.empty()) {
    std::cerr << "laserbt calibrate: error: cannot read image '" << a.image << "'\n";
    return std::nullopt;
  }
  View v;
  v.image = drivers::ColorImage{bgr.cols, bgr.rows, {}};
  v.image.bgr.assign(bgr.data, bgr.data + bgr.total() * 3);
  v.K.width = bgr.cols;
  v.K.height = bgr.rows;
  if (!a.intrinsics.empty()) {
    v.K.fx = a.intrinsics[0];
    v.K.fy = a.intrinsics[1];
    v.K.cx = a.intrinsics[2];
    v.K.cy = a.intrinsics[3];
  } else if (bgr.cols != 640 || bgr.rows != 480) {
    std::cerr << "laserbt calibrate: error: image is " << bgr.cols << "x" << bgr.rows
              << "; the default intrinsics are for 640x480, pass --intrinsics\n";
    return std::nullopt;
  }
  code = 0;
  return v;
}

// Up to --frames frames of --recording that have a colour image, with their recorded
// intrinsics, or nothing after an error message.
std::optional<std::vector<View>> recordingViews(const CalibrateArgs& a, int& code) {
  code = 2;
  std::optional<drivers::Recording> rec;
  try {
    rec = drivers::Recording::open(a.recording);
  } catch (const std::exception& e) {
    std::cerr << "laserbt calibrate: error: " << e.what() << "\n";
    return std::nullopt;
  }
  std::vector<View> views;
  drivers::RgbdFrame frame;
  for (std::size_t i = 0; i < rec->frameCount() && static_cast<int>(views.size()) < a.frames; ++i) {
    if (rec->frame(i).color_file.empty()) continue;
    const drivers::RecordResult r = rec->loadFrame(i, frame);
    if (!r.ok()) {
      std::cerr << "laserbt calibrate: error: " << r.message << "\n";
      return std::nullopt;
    }
    views.push_back({frame.color, frame.intrinsics});
  }
  if (views.empty()) {
    std::cerr << "laserbt calibrate: error: recording '" << a.recording
              << "' holds no frame with a colour image\n";
    return std::nullopt;
  }
  code = 0;
  return views;
}

int calibrate(const CalibrateArgs& a) {
  if (a.image.empty() == a.recording.empty()) {
    std::cerr << "laserbt calibrate: error: give either --image or --recording\n";
    return 2;
  }
  if (!a.recording.empty() && !a.intrinsics.empty()) {
    std::cerr << "laserbt calibrate: error: --intrinsics is for --image; a recording's frames "
                 "carry the intrinsics their camera recorded\n";
    return 2;
  }
  if (a.frames < 1) {
    std::cerr << "laserbt calibrate: error: --frames must be at least 1, got " << a.frames << "\n";
    return 2;
  }
  int code = 0;
  std::vector<View> views;
  if (!a.image.empty()) {
    std::optional<View> v = imageView(a, code);
    if (!v) return code;
    views.push_back(std::move(*v));
  } else {
    std::optional<std::vector<View>> v = recordingViews(a, code);
    if (!v) return code;
    views = std::move(*v);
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
  std::vector<Eigen::Isometry3d> poses;
  std::set<int> seen;
  int not_found = 0, unsolved = 0;
  double reprojection = 0.0, edge_rms = 0.0;
  int edge_points = 0;
  for (const View& v : views) {
    perception::CalibrationResult r;
    try {
      r = perception::calibrateFromMarker(v.image, v.K, marker);
    } catch (const std::invalid_argument& e) {
      std::cerr << "laserbt calibrate: error: " << e.what() << "\n";
      return 2;
    }
    seen.insert(r.ids_seen.begin(), r.ids_seen.end());
    if (r.status == perception::CalibrationStatus::kMarkerNotFound ||
        r.status == perception::CalibrationStatus::kInvalidImage) {
      ++not_found;
      continue;
    }
    if (r.status != perception::CalibrationStatus::kOk) {
      ++unsolved;
      continue;
    }
    poses.push_back(r.X_BaseCamera);
    reprojection = std::max(reprojection, r.reprojection_error_px);
    edge_rms = std::max(edge_rms, r.edge_rms_px);
    edge_points = poses.size() == 1 ? r.edge_points : std::min(edge_points, r.edge_points);
  }
  const std::string where =
      views.size() == 1 && a.recording.empty() ? a.image : "recording '" + a.recording + "'";
  if (poses.empty()) {
    if (unsolved > 0) {
      std::cerr << "laserbt calibrate: error: " << where << ": marker " << a.marker_id
                << " was found but its pose could not be solved (a marker seen nearly edge-on "
                   "or too small in the image)\n";
    } else {
      std::cerr << "laserbt calibrate: error: " << where << ": marker " << a.marker_id
                << " of dictionary " << a.dictionary << " is not in "
                << (a.recording.empty() ? "the image" : "any of its frames") << "; "
                << seenMarkers(seen, a.dictionary) << "\n";
    }
    return 1;
  }
  const perception::CombinedPose pose = perception::combineCameraPoses(poses, kOutlierM);
  const Eigen::Vector3d t = pose.X_BaseCamera.translation();
  const Eigen::Quaterniond q(pose.X_BaseCamera.rotation());
  std::cout << "X_BaseCamera: position [m] " << t.transpose() << ", quaternion (w x y z) " << q.w()
            << " " << q.x() << " " << q.y() << " " << q.z() << "\n"
            << "reprojection error " << reprojection << " px (corners); refined on " << edge_points
            << " cell-edge points, RMS " << edge_rms << " px"
            << (views.size() > 1 ? " (the worst frame's)" : "") << "\n";
  if (views.size() > 1) {
    std::cout << "from " << pose.used << " of " << views.size() << " frames";
    if (not_found + unsolved > 0) {
      std::cout << " (" << not_found + unsolved << " without a solved marker)";
    }
    if (pose.rejected > 0) {
      std::cout << " (" << pose.rejected << " more than " << kOutlierM * 1000.0
                << " mm from the others left out)";
    }
    std::cout << "; they agree within " << pose.position_spread_m * 1000.0 << " mm and "
              << pose.angle_spread_deg << " degrees\n";
    if (pose.position_spread_m > kSpreadWarnM || pose.angle_spread_deg > kSpreadWarnDeg) {
      std::cerr << "laserbt calibrate: warning: the frames disagree by more than "
                << kSpreadWarnM * 1000.0 << " mm or " << kSpreadWarnDeg
                << " degrees: the camera or the marker moved during the recording, or the "
                   "marker is small in the image\n";
    }
  }
  // The camera sees the printed face, so it lies on the side the marker's z axis points to. A
  // pose that turns the face to the floor (roll or pitch near 180 degrees) puts the camera
  // under the table: a marker on the table lies face up, a marker on a wall faces sideways.
  const Eigen::Vector3d face = marker.X_BaseMarker.linear().col(2);
  if (face.z() < 0.0) {
    std::cerr << "laserbt calibrate: warning: --marker-pose turns the printed face down, so the "
                 "camera comes out "
              << std::fixed << std::setprecision(3)
              << std::abs(t.z() - marker.X_BaseMarker.translation().z()) << " m "
              << (t.z() < marker.X_BaseMarker.translation().z() ? "below" : "above")
              << " the marker; roll and pitch are 0 for a marker lying face up on the table\n"
              << std::defaultfloat;
  }
  if (!perception::writeCalibration(a.out, pose.X_BaseCamera, &marker, reprojection)) {
    std::cerr << "laserbt calibrate: error: cannot write '" << a.out << "'\n";
    return 2;
  }
  std::cout << "wrote " << a.out << "\n";
  if (a.json) {
    nlohmann::json j;
    j["position"] = {t.x(), t.y(), t.z()};
    j["quaternion_wxyz"] = {q.w(), q.x(), q.y(), q.z()};
    j["reprojection_error_px"] = reprojection;
    j["edge_points"] = edge_points;
    j["edge_rms_px"] = edge_rms;
    j["frames_read"] = views.size();
    j["frames_used"] = pose.used;
    j["frames_without_marker"] = not_found + unsolved;
    j["frames_left_out"] = pose.rejected;
    j["position_spread_m"] = pose.position_spread_m;
    j["angle_spread_deg"] = pose.angle_spread_deg;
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
  cmd->add_option("--image", a->image, "Colour image showing the marker");
  cmd->add_option("--recording", a->recording,
                  "A recording of the camera (the daemon's <record>) showing the marker; each "
                  "frame with its own intrinsics, the poses averaged");
  cmd->add_option("--frames", a->frames, "With --recording: how many frames to use (30)");
  cmd->add_option("--marker-pose", a->marker_pose,
                  "Marker pose in base_link: x,y,z [m],roll,pitch,yaw [rad]")
      ->required()
      ->expected(6)
      ->delimiter(',');
  cmd->add_option("--marker-side", a->marker_side, "Side of the black square [m] (0.1)");
  cmd->add_option("--marker-id", a->marker_id, "Marker id (0)");
  cmd->add_option("--dictionary", a->dictionary, "cv::aruco predefined dictionary (0 = 4x4_50)");
  cmd->add_option("--intrinsics", a->intrinsics,
                  "With --image: fx,fy,cx,cy [px] (default: D435 at 640x480)")
      ->expected(4)
      ->delimiter(',');
  cmd->add_option("--out", a->out, "Calibration file to write (calibration.xml)");
  cmd->add_flag("--json", a->json, "End with one JSON object on the last line");
  cmd->callback([a, &result] { result.exit_code = calibrate(*a); });
}

}  // namespace laserbt::apps
