#include "perception/aruco_calibration.h"

#include <tinyxml2.h>

#include <opencv2/aruco.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <vector>

namespace laserbt::perception {

namespace {

constexpr int kMinEdgeObservations = 24;
constexpr double kMaxCornerDisagreementPx = 2.0;

cv::Ptr<cv::aruco::Dictionary> dictionaryFor(int id) {
  if (id < cv::aruco::DICT_4X4_50 || id > cv::aruco::DICT_APRILTAG_36h11) {
    throw std::invalid_argument("calibrateFromMarker: unknown ArUco dictionary " +
                                std::to_string(id));
  }
  return cv::aruco::getPredefinedDictionary(id);
}

// One straight boundary between a black and a white cell of the printed marker, in the marker
// frame [m]: from a to b, with `dark_to_light` the in-plane unit normal pointing to the white side.
struct MarkerEdge {
  Eigen::Vector3d a;
  Eigen::Vector3d b;
  Eigen::Vector3d dark_to_light;
};

// The black/white cell boundaries of the marker, including the outer border against the white
// quiet zone. The marker is (markerSize + 2)^2 cells (data bits plus the black border); cell
// (row 0, col 0) is the image's top-left, i.e. marker-frame (-side/2, +side/2).
std::vector<MarkerEdge> markerEdges(const cv::aruco::Dictionary& dict, int id, double side) {
  const int n = dict.markerSize + 2;
  cv::Mat cells;  // one pixel per cell: 0 black, 255 white
  dict.drawMarker(id, n, cells, 1);
  const auto white = [&](int r, int c) {
    return r < 0 || c < 0 || r >= n || c >= n || cells.at<std::uint8_t>(r, c) > 127;
  };
  const double cell = side / n;
  const double h = side / 2.0;
  const auto at = [&](double col, double row) {
    return Eigen::Vector3d(-h + col * cell, h - row * cell, 0.0);
  };
  std::vector<MarkerEdge> edges;
  for (int r = 0; r <= n; ++r) {
    for (int c = 0; c <= n; ++c) {
      // Vertical boundary left of cell (r, c), between cells (r, c - 1) and (r, c).
      if (r < n && white(r, c - 1) != white(r, c)) {
        const double sign = white(r, c) ? 1.0 : -1.0;  // marker +x is the image's right
        edges.push_back({at(c, r), at(c, r + 1), Eigen::Vector3d(sign, 0.0, 0.0)});
      }
      // Horizontal boundary above cell (r, c), between cells (r - 1, c) and (r, c).
      if (c < n && white(r - 1, c) != white(r, c)) {
        const double sign = white(r, c) ? -1.0 : 1.0;  // marker +y is the image's top
        edges.push_back({at(c, r), at(c + 1, r), Eigen::Vector3d(0.0, sign, 0.0)});
      }
    }
  }
  return edges;
}

// Pinhole projection of a point in the camera optical frame [m] to pixels (centres at .0).
Eigen::Vector2d projectPoint(const drivers::CameraIntrinsics& K, const Eigen::Vector3d& p) {
  return {K.fx * p.x() / p.z() + K.cx, K.fy * p.y() / p.z() + K.cy};
}

// Bilinear sample of a single-channel float image at (x, y) [px, centres at .0]; false outside.
bool sampleGray(const cv::Mat& gray, double x, double y, double& value) {
  if (!(x >= 0.0 && y >= 0.0 && x <= gray.cols - 1.0 && y <= gray.rows - 1.0)) return false;
  const int x0 = std::min(static_cast<int>(x), gray.cols - 2);
  const int y0 = std::min(static_cast<int>(y), gray.rows - 2);
  const double ax = x - x0;
  const double ay = y - y0;
  const float* r0 = gray.ptr<float>(y0);
  const float* r1 = gray.ptr<float>(y0 + 1);
  value = (r0[x0] * (1.0 - ax) + r0[x0 + 1] * ax) * (1.0 - ay) +
          (r1[x0] * (1.0 - ax) + r1[x0 + 1] * ax) * ay;
  return true;
}

// One edge measurement: `q` is where the image crosses the middle level between the dark and the
// light side [px]; the model says q lies on the projection of the 3D line through a and b.
struct EdgeObservation {
  Eigen::Vector3d a;  // marker frame [m]
  Eigen::Vector3d b;
  Eigen::Vector2d q;  // [px]
};

// Measures the marker's cell boundaries in the image around their projection under
// X_CameraMarker. Each boundary is sampled in its middle part (away from the cell corners, where
// the neighbouring cells blur in); across it, the grey profile is read over +-0.4 cell and the
// crossing of the mid level between its two plateaus is the edge (a symmetric blur keeps a step's
// mid-level crossing in place, unlike a corner's apparent position, which moves inwards).
void measureEdges(const cv::Mat& gray, const drivers::CameraIntrinsics& K,
                  const std::vector<MarkerEdge>& edges, double cell,
                  const Eigen::Isometry3d& X_CameraMarker, std::vector<EdgeObservation>& out) {
  constexpr double kAlong[] = {0.3, 0.5, 0.7};
  constexpr int kSamples = 33;
  constexpr double kMinContrast = 20.0;  // grey levels between the plateaus
  out.clear();
  std::array<double, kSamples> profile{};
  for (const MarkerEdge& e : edges) {
    for (const double f : kAlong) {
      const Eigen::Vector3d p = e.a + f * (e.b - e.a);
      const Eigen::Vector3d dark = X_CameraMarker * (p - 0.4 * cell * e.dark_to_light);
      const Eigen::Vector3d light = X_CameraMarker * (p + 0.4 * cell * e.dark_to_light);
      if (dark.z() <= 0.0 || light.z() <= 0.0) continue;
      const Eigen::Vector2d s0 = projectPoint(K, dark);
      const Eigen::Vector2d s1 = projectPoint(K, light);
      if ((s1 - s0).norm() < 2.0) continue;  // too small in the image to tell the edge
      bool inside = true;
      for (int i = 0; i < kSamples && inside; ++i) {
        const Eigen::Vector2d s = s0 + (s1 - s0) * (static_cast<double>(i) / (kSamples - 1));
        inside = sampleGray(gray, s.x(), s.y(), profile[static_cast<std::size_t>(i)]);
      }
      if (!inside) continue;
      constexpr int kPlateau = kSamples / 5;
      double lo = 0.0;
      double hi = 0.0;
      for (int i = 0; i < kPlateau; ++i) {
        lo += profile[static_cast<std::size_t>(i)];
        hi += profile[static_cast<std::size_t>(kSamples - 1 - i)];
      }
      lo /= kPlateau;
      hi /= kPlateau;
      if (hi - lo < kMinContrast) continue;  // wrong polarity, occluded or washed out
      const double mid = 0.5 * (lo + hi);
      // The crossing nearest the profile centre.
      double best = -1.0;
      for (int i = 0; i + 1 < kSamples; ++i) {
        const double v0 = profile[static_cast<std::size_t>(i)] - mid;
        const double v1 = profile[static_cast<std::size_t>(i + 1)] - mid;
        if ((v0 < 0.0) == (v1 < 0.0)) continue;
        const double t = (i + v0 / (v0 - v1)) / (kSamples - 1);
        if (best < 0.0 || std::abs(t - 0.5) < std::abs(best - 0.5)) best = t;
      }
      if (best < 0.0) continue;
      out.push_back({e.a, e.b, s0 + (s1 - s0) * best});
    }
  }
}

// Signed distance [px] of each observation to the projected line of its edge.
void edgeResiduals(const drivers::CameraIntrinsics& K, const Eigen::Isometry3d& X_CameraMarker,
                   const std::vector<EdgeObservation>& obs, Eigen::VectorXd& r) {
  r.resize(static_cast<Eigen::Index>(obs.size()));
  for (std::size_t i = 0; i < obs.size(); ++i) {
    const Eigen::Vector3d a = X_CameraMarker * obs[i].a;
    const Eigen::Vector3d b = X_CameraMarker * obs[i].b;
    if (a.z() <= 1e-6 || b.z() <= 1e-6) {
      r[static_cast<Eigen::Index>(i)] = 1e3;
      continue;
    }
    const Eigen::Vector2d pa = projectPoint(K, a);
    const Eigen::Vector2d d = (projectPoint(K, b) - pa).normalized();
    const Eigen::Vector2d n(-d.y(), d.x());
    r[static_cast<Eigen::Index>(i)] = n.dot(obs[i].q - pa);
  }
}

// Small pose change: rotation vector w [rad] and translation v [m], applied on the left (in the
// camera frame).
Eigen::Isometry3d perturb(const Eigen::Isometry3d& X, const Eigen::Matrix<double, 6, 1>& delta) {
  Eigen::Isometry3d D = Eigen::Isometry3d::Identity();
  const Eigen::Vector3d w = delta.head<3>();
  if (w.norm() > 0.0) D.linear() = Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix();
  D.translation() = delta.tail<3>();
  return D * X;
}

// Gauss-Newton with Huber weights on the point-to-line residuals. Returns the RMS residual [px]
// of the inliers at the end.
double solveEdgePose(const drivers::CameraIntrinsics& K, const std::vector<EdgeObservation>& obs,
                     Eigen::Isometry3d& X_CameraMarker) {
  constexpr double kHuber = 0.5;  // [px]
  Eigen::VectorXd r, rp, rm;
  Eigen::MatrixXd J(static_cast<Eigen::Index>(obs.size()), 6);
  for (int iter = 0; iter < 10; ++iter) {
    edgeResiduals(K, X_CameraMarker, obs, r);
    // Central differences: 1e-6 rad or 1e-6 m moves a point at ~1 m by ~6e-4 px.
    constexpr double kStep = 1e-6;
    for (int j = 0; j < 6; ++j) {
      Eigen::Matrix<double, 6, 1> step = Eigen::Matrix<double, 6, 1>::Zero();
      step[j] = kStep;
      edgeResiduals(K, perturb(X_CameraMarker, step), obs, rp);
      edgeResiduals(K, perturb(X_CameraMarker, -step), obs, rm);
      J.col(j) = (rp - rm) / (2.0 * kStep);
    }
    Eigen::VectorXd w(r.size());
    for (Eigen::Index i = 0; i < r.size(); ++i) {
      w[i] = std::abs(r[i]) <= kHuber ? 1.0 : kHuber / std::abs(r[i]);
    }
    const Eigen::Matrix<double, 6, 6> A = J.transpose() * w.asDiagonal() * J;
    const Eigen::Matrix<double, 6, 1> g = J.transpose() * w.asDiagonal() * r;
    const Eigen::Matrix<double, 6, 1> delta = A.ldlt().solve(-g);
    if (!delta.allFinite()) break;
    X_CameraMarker = perturb(X_CameraMarker, delta);
    if (delta.head<3>().norm() < 1e-9 && delta.tail<3>().norm() < 1e-9) break;
  }
  edgeResiduals(K, X_CameraMarker, obs, r);
  double sum2 = 0.0;
  int n = 0;
  for (Eigen::Index i = 0; i < r.size(); ++i) {
    if (std::abs(r[i]) <= 3.0 * kHuber) {
      sum2 += r[i] * r[i];
      ++n;
    }
  }
  return n > 0 ? std::sqrt(sum2 / n) : 0.0;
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
  if (!image.wellFormed()) {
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
  result.ids_seen = ids;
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
  cv::Matx33d R;
  cv::Rodrigues(rvec, R);
  Eigen::Matrix3d Re;
  cv::cv2eigen(R, Re);
  Eigen::Isometry3d X_CameraMarker = Eigen::Isometry3d::Identity();
  X_CameraMarker.linear() = Re;
  X_CameraMarker.translation() = Eigen::Vector3d(tvec[0], tvec[1], tvec[2]);
  // Four corners pin the marker's tilt poorly, and a blurred corner's apparent position moves
  // inwards; refine on the many black/white cell boundaries instead, re-measured at each pose.
  cv::Mat gray;
  cv::cvtColor(bgr, gray, cv::COLOR_BGR2GRAY);
  gray.convertTo(gray, CV_32F);
  const std::vector<MarkerEdge> edges = markerEdges(*dict, marker.id, marker.side_m);
  const double cell = marker.side_m / (dict->markerSize + 2);
  std::vector<EdgeObservation> obs;
  Eigen::Isometry3d X_refined = X_CameraMarker;
  double edge_rms = 0.0;
  for (int round = 0; round < 3; ++round) {
    measureEdges(gray, K, edges, cell, X_refined, obs);
    if (static_cast<int>(obs.size()) < kMinEdgeObservations) break;
    edge_rms = solveEdgePose(K, obs, X_refined);
  }
  // Keep the refined pose only when it was well measured and agrees with the corners.
  bool refined = static_cast<int>(obs.size()) >= kMinEdgeObservations;
  for (std::size_t i = 0; i < 4 && refined; ++i) {
    const Eigen::Vector3d c = X_refined * Eigen::Vector3d(object[i].x, object[i].y, 0.0);
    refined =
        c.z() > 0.0 &&
        (projectPoint(K, c) - Eigen::Vector2d(corners[found][i].x, corners[found][i].y)).norm() <
            kMaxCornerDisagreementPx;
  }
  if (refined) {
    X_CameraMarker = X_refined;
    result.edge_points = static_cast<int>(obs.size());
    result.edge_rms_px = edge_rms;
  }
  double sum2 = 0.0;
  for (std::size_t i = 0; i < 4; ++i) {
    const Eigen::Vector2d d =
        projectPoint(K, X_CameraMarker * Eigen::Vector3d(object[i].x, object[i].y, 0.0)) -
        Eigen::Vector2d(corners[found][i].x, corners[found][i].y);
    sum2 += d.squaredNorm();
  }
  result.reprojection_error_px = std::sqrt(sum2 / 4.0);
  result.X_CameraMarker = X_CameraMarker;
  result.X_BaseCamera = marker.X_BaseMarker * result.X_CameraMarker.inverse();
  result.status = CalibrationStatus::kOk;
  return result;
}

CombinedPose combineCameraPoses(const std::vector<Eigen::Isometry3d>& poses, double outlier_m) {
  if (poses.empty()) throw std::invalid_argument("combineCameraPoses: no poses");
  if (!(outlier_m > 0.0)) {
    throw std::invalid_argument("combineCameraPoses: outlier_m must be > 0");
  }
  Eigen::Vector3d median;
  std::vector<double> axis(poses.size());
  for (int k = 0; k < 3; ++k) {
    for (std::size_t i = 0; i < poses.size(); ++i) axis[i] = poses[i].translation()(k);
    const auto mid = axis.begin() + static_cast<std::ptrdiff_t>(axis.size() / 2);
    std::nth_element(axis.begin(), mid, axis.end());
    median(k) = *mid;
  }
  CombinedPose out;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Vector4d q_sum = Eigen::Vector4d::Zero();
  std::vector<const Eigen::Isometry3d*> used;
  const Eigen::Quaterniond first(poses.front().rotation());
  for (const Eigen::Isometry3d& pose : poses) {
    if ((pose.translation() - median).norm() > outlier_m) {
      ++out.rejected;
      continue;
    }
    used.push_back(&pose);
    position += pose.translation();
    Eigen::Quaterniond q(pose.rotation());
    if (q.dot(first) < 0.0) q.coeffs() = -q.coeffs();
    q_sum += q.coeffs();
  }
  if (used.empty()) {  // no two poses within outlier_m of the median: keep the median's nearest
    const auto nearest = std::min_element(
        poses.begin(), poses.end(), [&](const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
          return (a.translation() - median).norm() < (b.translation() - median).norm();
        });
    used.push_back(&*nearest);
    position = nearest->translation();
    q_sum = Eigen::Quaterniond(nearest->rotation()).coeffs();
    out.rejected = static_cast<int>(poses.size()) - 1;
  }
  out.used = static_cast<int>(used.size());
  Eigen::Quaterniond q;
  q.coeffs() = q_sum.normalized();
  out.X_BaseCamera = Eigen::Translation3d(position / out.used) * q;
  for (const Eigen::Isometry3d* pose : used) {
    out.position_spread_m = std::max(out.position_spread_m,
                                     (pose->translation() - out.X_BaseCamera.translation()).norm());
    const double angle =
        Eigen::AngleAxisd(out.X_BaseCamera.rotation().transpose() * pose->rotation()).angle();
    out.angle_spread_deg = std::max(out.angle_spread_deg, angle * 180.0 / M_PI);
  }
  return out;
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
