#include "perception/aruco_calibration.h"

#include <tinyxml2.h>

#include <opencv2/aruco.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/core/eigen.hpp>

#include <cmath>
#include <cstdio>
#include <vector>

namespace laserbt::perception {

namespace {

cv::Ptr<cv::aruco::Dictionary> dictionaryFor(int id) {
  if (id < cv::aruco::DICT_4X4_50 || id > cv::aruco::DICT_APRILTAG_36h11) {
    throw std::invalid_argument("calibrateFromMarker: unknown ArUco dictionary " +
                                std::to_string(id));
  }
  return cv::aruco::getPredefinedDictionary(id);
}

}  // namespace

CalibrationResult calibrateFromMarker(const drivers::ColorImage& image,
                                      const drivers::CameraIntrinsics& K,
                                      const MarkerSpec& marker) {
  if (!(marker.side_m > 0.0)) {
    throw std::invalid_argument("calibrateFromMarker: marker side must be > 0 m, got " +
                                std::to_string(marker.side_m));
  }
  const cv::Ptr<cv::aruco::Dictionary> dict = dictionaryFor(marker.dictionary);
  CalibrationResult result;
  if (image.width <= 0 || image.height <= 0 ||
      image.bgr.size() != static_cast<std::size_t>(image.width) * image.height * 3) {
    result.status = CalibrationStatus::kInvalidImage;
    return result;
  }
  const cv::Mat bgr(image.height, image.width, CV_8UC3,
                    const_cast<std::uint8_t*>(image.bgr.data()));
  cv::Ptr<cv::aruco::DetectorParameters> params = cv::aruco::DetectorParameters::create();
  params->cornerRefinementMethod = cv::aruco::CORNER_REFINE_SUBPIX;
  params->cornerRefinementWinSize = 5;
  params->cornerRefinementMinAccuracy = 0.01;
  params->cornerRefinementMaxIterations = 50;
  std::vector<std::vector<cv::Point2f>> corners;
  std::vector<int> ids;
  cv::aruco::detectMarkers(bgr, dict, corners, ids, params);
  result.markers_seen = static_cast<int>(ids.size());
  int found = -1;
  for (std::size_t i = 0; i < ids.size(); ++i) {
    if (ids[i] == marker.id) found = static_cast<int>(i);
  }
  if (found < 0) {
    result.status = CalibrationStatus::kMarkerNotFound;
    return result;
  }
  // Marker corners in the marker frame, in detectMarkers' order (top-left first, clockwise).
  const float h = static_cast<float>(marker.side_m / 2.0);
  const std::vector<cv::Point3f> object = {{-h, h, 0}, {h, h, 0}, {h, -h, 0}, {-h, -h, 0}};
  const cv::Matx33d camera(K.fx, 0, K.cx, 0, K.fy, K.cy, 0, 0, 1);
  cv::Vec3d rvec, tvec;
  if (!cv::solvePnP(object, corners[found], camera, cv::noArray(), rvec, tvec, false,
                    cv::SOLVEPNP_IPPE_SQUARE)) {
    result.status = CalibrationStatus::kPoseFailed;
    return result;
  }
  // Polish with Levenberg-Marquardt on the 4 corners.
  cv::solvePnPRefineLM(object, corners[found], camera, cv::noArray(), rvec, tvec);
  std::vector<cv::Point2f> projected;
  cv::projectPoints(object, rvec, tvec, camera, cv::noArray(), projected);
  double sum2 = 0.0;
  for (std::size_t i = 0; i < 4; ++i) {
    const cv::Point2f d = projected[i] - corners[found][i];
    sum2 += d.dot(d);
  }
  result.reprojection_error_px = std::sqrt(sum2 / 4.0);
  cv::Matx33d R;
  cv::Rodrigues(rvec, R);
  Eigen::Matrix3d Re;
  cv::cv2eigen(R, Re);
  result.X_CameraMarker.linear() = Re;
  result.X_CameraMarker.translation() = Eigen::Vector3d(tvec[0], tvec[1], tvec[2]);
  result.X_BaseCamera = marker.X_BaseMarker * result.X_CameraMarker.inverse();
  result.status = CalibrationStatus::kOk;
  return result;
}

bool writeCalibration(const std::string& path, const Eigen::Isometry3d& X_BaseCamera,
                      const MarkerSpec* marker, double reprojection_error_px) {
  tinyxml2::XMLDocument doc;
  doc.InsertEndChild(doc.NewDeclaration());
  tinyxml2::XMLElement* root = doc.NewElement("calibration");
  doc.InsertEndChild(root);
  root->InsertEndChild(doc.NewComment(
      " pose of the camera optical frame (x right, y down, z forward) in base_link [m] "));
  tinyxml2::XMLElement* pose = doc.NewElement("camera_pose");
  pose->SetAttribute("parent", "base_link");
  pose->SetAttribute("child", "camera_optical");
  const Eigen::Vector3d t = X_BaseCamera.translation();
  const Eigen::Quaterniond q(X_BaseCamera.rotation());
  pose->SetAttribute("x", t.x());
  pose->SetAttribute("y", t.y());
  pose->SetAttribute("z", t.z());
  pose->SetAttribute("qw", q.w());
  pose->SetAttribute("qx", q.x());
  pose->SetAttribute("qy", q.y());
  pose->SetAttribute("qz", q.z());
  root->InsertEndChild(pose);
  if (marker != nullptr) {
    tinyxml2::XMLElement* m = doc.NewElement("marker");
    m->SetAttribute("dictionary", marker->dictionary);
    m->SetAttribute("id", marker->id);
    m->SetAttribute("side", marker->side_m);
    m->SetAttribute("reprojection_error_px", reprojection_error_px);
    root->InsertEndChild(m);
  }
  return doc.SaveFile(path.c_str()) == tinyxml2::XML_SUCCESS;
}

Calibration loadCalibration(const std::string& path) {
  auto fail = [&](int line, const std::string& msg) {
    return std::runtime_error(path + ":" + std::to_string(line) + ": error: " + msg);
  };
  tinyxml2::XMLDocument doc;
  if (doc.LoadFile(path.c_str()) != tinyxml2::XML_SUCCESS) {
    throw fail(doc.ErrorLineNum(), std::string("cannot read calibration: ") + doc.ErrorStr());
  }
  const tinyxml2::XMLElement* root = doc.RootElement();
  if (root == nullptr || std::string(root->Name()) != "calibration") {
    throw fail(root ? root->GetLineNum() : 1, "root element must be <calibration>");
  }
  const tinyxml2::XMLElement* pose = root->FirstChildElement("camera_pose");
  if (pose == nullptr) throw fail(root->GetLineNum(), "<calibration> needs a <camera_pose>");
  double v[7];
  const char* names[7] = {"x", "y", "z", "qw", "qx", "qy", "qz"};
  for (int i = 0; i < 7; ++i) {
    if (pose->QueryDoubleAttribute(names[i], &v[i]) != tinyxml2::XML_SUCCESS ||
        !std::isfinite(v[i])) {
      throw fail(pose->GetLineNum(),
                 std::string("<camera_pose> needs a numeric attribute '") + names[i] + "'");
    }
  }
  Eigen::Quaterniond q(v[3], v[4], v[5], v[6]);
  if (!(q.norm() > 1e-6)) throw fail(pose->GetLineNum(), "<camera_pose> quaternion is zero");
  q.normalize();
  Calibration c;
  c.X_BaseCamera = Eigen::Translation3d(v[0], v[1], v[2]) * q;
  return c;
}

}  // namespace laserbt::perception
