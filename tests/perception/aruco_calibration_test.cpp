#include "perception/aruco_calibration.h"

#include <gtest/gtest.h>

#include <opencv2/aruco.hpp>
#include <opencv2/core.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>

#include "drivers/sim/camera_renderer.h"
#include "drivers/sim/reference_scene.h"
#include "drivers/sim/textures.h"

namespace laserbt::perception {
namespace {

double angleDeg(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return Eigen::AngleAxisd(a.rotation().transpose() * b.rotation()).angle() * 180.0 / M_PI;
}

Eigen::Isometry3d markerOnTable(double x, double y, double yaw) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(x, y, 0.001);
  X.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return X;
}

// Draws the marker into a grey image by warping OpenCV's marker picture with the homography of
// the given pose (an image made without the simulator). Each pixel is the mean of the marker over
// the pixel's area, as a camera integrates light: warpPerspective samples a single point per
// pixel (it treats INTER_AREA as INTER_LINEAR), which at this ~7:1 reduction gives a binary image
// whose edges sit on whole pixels -- up to half a pixel off, which cost millimetres at 1 m. So the
// warp is done at kSuper times the resolution and box-averaged down.
drivers::ColorImage warpedMarker(const drivers::CameraIntrinsics& K,
                                 const Eigen::Isometry3d& X_CameraMarker, double side, int id) {
  constexpr int kSuper = 8;
  cv::Mat marker;
  cv::aruco::drawMarker(cv::aruco::getPredefinedDictionary(cv::aruco::DICT_4X4_50), id, 600, marker,
                        1);
  // Quiet zone: a white border of one bit (100 px) around the 600 px marker.
  cv::Mat padded(800, 800, CV_8U, cv::Scalar(255));
  marker.copyTo(padded(cv::Rect(100, 100, 600, 600)));
  const double s = side * 800.0 / 600.0 / 2.0;  // half side of the padded square [m]
  std::vector<cv::Point2f> src = {{0, 0}, {800, 0}, {800, 800}, {0, 800}};
  std::vector<cv::Point2f> dst;
  for (const auto& [mx, my] :
       std::vector<std::pair<double, double>>{{-s, s}, {s, s}, {s, -s}, {-s, -s}}) {
    const Eigen::Vector3d p = X_CameraMarker * Eigen::Vector3d(mx, my, 0.0);
    // Pixel (centres at .0) to the supersampled grid: u -> kSuper * (u + 0.5) - 0.5, so that
    // the kSuper x kSuper block averaged into pixel u is centred on it.
    dst.emplace_back(static_cast<float>(kSuper * (K.fx * p.x() / p.z() + K.cx + 0.5) - 0.5),
                     static_cast<float>(kSuper * (K.fy * p.y() / p.z() + K.cy + 0.5) - 0.5));
  }
  // The picture's outer edges are pixel borders: with pixel centres at integers they lie at
  // -0.5 and 799.5.
  for (auto& p : src) p -= cv::Point2f(0.5f, 0.5f);
  const cv::Mat H = cv::getPerspectiveTransform(src, dst);
  cv::Mat fine(K.height * kSuper, K.width * kSuper, CV_8U, cv::Scalar(120));
  cv::warpPerspective(padded, fine, H, fine.size(), cv::INTER_LINEAR, cv::BORDER_TRANSPARENT);
  cv::Mat gray;
  cv::resize(fine, gray, cv::Size(K.width, K.height), 0.0, 0.0, cv::INTER_AREA);
  cv::Mat bgr;
  cv::cvtColor(gray, bgr, cv::COLOR_GRAY2BGR);
  drivers::ColorImage img{K.width, K.height, {}};
  img.bgr.assign(bgr.data, bgr.data + bgr.total() * 3);
  return img;
}

// The camera on the reference pole (0.4, -0.9, 0.9), optical axis through `target` (about 45
// degrees down onto the table), image x horizontal.
Eigen::Isometry3d poleCameraLookingAt(const Eigen::Vector3d& target) {
  Eigen::Isometry3d X_BaseCamera = Eigen::Isometry3d::Identity();
  X_BaseCamera.translation() = Eigen::Vector3d(0.4, -0.9, 0.9);
  const Eigen::Vector3d z = (target - X_BaseCamera.translation()).normalized();
  const Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ()).normalized();
  X_BaseCamera.linear() << x, z.cross(x), z;
  return X_BaseCamera;
}

TEST(ArucoCalibration, RecoversTheCameraPoseFromAWarpedMarker) {
  const drivers::CameraIntrinsics K;
  MarkerSpec spec;
  spec.id = 3;
  spec.side_m = 0.15;
  spec.X_BaseMarker = markerOnTable(0.35, -0.2, 0.3);
  const Eigen::Isometry3d X_BaseCamera = poleCameraLookingAt(spec.X_BaseMarker.translation());
  const drivers::ColorImage img =
      warpedMarker(K, X_BaseCamera.inverse() * spec.X_BaseMarker, spec.side_m, spec.id);
  const CalibrationResult r = calibrateFromMarker(img, K, spec);
  ASSERT_EQ(r.status, CalibrationStatus::kOk);
  EXPECT_LT((r.X_BaseCamera.translation() - X_BaseCamera.translation()).norm(), 0.005);
  EXPECT_LT(angleDeg(r.X_BaseCamera, X_BaseCamera), 0.5);
  EXPECT_LT(r.reprojection_error_px, 1.0);
}

// The expectation: on a rendered marker the camera pose comes back within 5 mm and
// 0.5 degrees.
TEST(ArucoCalibration, RecoversTheCameraPoseFromARenderedMarker) {
  using namespace laserbt::drivers::sim;
  const Eigen::Isometry3d poses[] = {markerOnTable(0.35, -0.15, 0.0),
                                     markerOnTable(0.5, 0.05, 0.6)};
  std::mt19937_64 rng(99);
  for (const Eigen::Isometry3d& X_BaseMarker : poses) {
    ReferenceSceneOptions options;
    options.objects = false;
    Scene scene = makeReferenceScene(options);
    addArucoMarker(scene, X_BaseMarker, 0.15, 0, 7);
    CameraRenderer renderer{CameraParams{}};
    const RenderedFrame f = renderer.render(scene, std::nullopt, rng);
    MarkerSpec spec;
    spec.dictionary = 0;
    spec.id = 7;
    spec.side_m = 0.15;
    spec.X_BaseMarker = X_BaseMarker;
    const CalibrationResult r = calibrateFromMarker(f.frame.color, f.frame.intrinsics, spec);
    ASSERT_EQ(r.status, CalibrationStatus::kOk);
    const Eigen::Isometry3d truth = renderer.params().X_BaseCamera;
    EXPECT_LT((r.X_BaseCamera.translation() - truth.translation()).norm(), 0.005)
        << r.X_BaseCamera.translation().transpose() << " vs " << truth.translation().transpose();
    EXPECT_LT(angleDeg(r.X_BaseCamera, truth), 0.5);
    // The pose comes from the cell boundaries, not from the four corners alone.
    EXPECT_GE(r.edge_points, 100);
    EXPECT_LT(r.edge_rms_px, 0.2);
    EXPECT_EQ(r.ids_seen, std::vector<int>{7});
  }
}

// Regression: the corners alone (IPPE + LM on 4 points) were 4 to 9 mm off on the rendered
// frames above, blurred corners being found ~0.2 px inside the marker; on this blurred, noisy
// (seeded) image they were 9.1 mm off. The cell-boundary points give the pose.
TEST(ArucoCalibration, RecoversThePoseFromABlurredNoisyWarpedMarker) {
  const drivers::CameraIntrinsics K;
  MarkerSpec spec;
  spec.id = 11;
  spec.side_m = 0.15;
  spec.X_BaseMarker = markerOnTable(0.5, 0.1, -0.7);
  const Eigen::Isometry3d X_BaseCamera = poleCameraLookingAt(spec.X_BaseMarker.translation());
  drivers::ColorImage img =
      warpedMarker(K, X_BaseCamera.inverse() * spec.X_BaseMarker, spec.side_m, spec.id);
  cv::Mat bgr(img.height, img.width, CV_8UC3, img.bgr.data());
  cv::GaussianBlur(bgr, bgr, cv::Size(5, 5), 0.8);
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise(0.0, 2.0);
  for (std::uint8_t& v : img.bgr) {
    v = static_cast<std::uint8_t>(std::clamp(v + noise(rng), 0.0, 255.0));
  }
  const CalibrationResult r = calibrateFromMarker(img, K, spec);
  ASSERT_EQ(r.status, CalibrationStatus::kOk);
  EXPECT_GE(r.edge_points, 100);
  EXPECT_LT((r.X_BaseCamera.translation() - X_BaseCamera.translation()).norm(), 0.005);
  EXPECT_LT(angleDeg(r.X_BaseCamera, X_BaseCamera), 0.5);
}

TEST(ArucoCalibration, MissingMarkerAndBadImageAreValues) {
  const drivers::CameraIntrinsics K;
  drivers::ColorImage blank{640, 480, std::vector<std::uint8_t>(640 * 480 * 3, 128)};
  MarkerSpec spec;
  const CalibrationResult none = calibrateFromMarker(blank, K, spec);
  EXPECT_EQ(none.status, CalibrationStatus::kMarkerNotFound);
  EXPECT_TRUE(none.ids_seen.empty());
  blank.bgr.resize(10);
  EXPECT_EQ(calibrateFromMarker(blank, K, spec).status, CalibrationStatus::kInvalidImage);
  spec.side_m = 0.0;
  try {
    calibrateFromMarker(blank, K, spec);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "calibrateFromMarker: marker side must be > 0 m, got 0.000000");
  }
}

// The quaternions of two nearby rotations can come out on opposite sides (q and -q are one
// rotation): Eigen's conversion from a matrix changes its formula where the trace passes 0, at
// 120 degrees, and about -x the sign flips there. Averaged as they come, 119.8 and 120.2
// degrees about -x would give a rotation near 0.
TEST(ArucoCalibration, CombinedPoseIsTheMeanOfTheFramesThatAgree) {
  Eigen::Isometry3d truth = Eigen::Isometry3d::Identity();
  truth.translation() = Eigen::Vector3d(0.4, -0.9, 0.9);
  truth.linear() =
      Eigen::AngleAxisd(2.0 * M_PI / 3.0, -Eigen::Vector3d::UnitX()).toRotationMatrix();
  const double tilt = 0.2 * M_PI / 180.0;
  std::vector<Eigen::Isometry3d> poses;
  for (const double sign : {1.0, -1.0}) {
    Eigen::Isometry3d pose = truth;
    pose.translation() += Eigen::Vector3d(sign * 0.002, 0.0, 0.0);
    pose.linear() = truth.linear() * Eigen::AngleAxisd(sign * tilt, -Eigen::Vector3d::UnitX());
    poses.push_back(pose);
  }
  const double q0 =
      Eigen::Quaterniond(poses[0].rotation()).dot(Eigen::Quaterniond(poses[1].rotation()));
  EXPECT_LT(q0, 0.0) << "the two quaternions should come out on opposite sides";
  Eigen::Isometry3d misread = truth;
  misread.translation() += Eigen::Vector3d(0.0, 0.03, 0.0);
  poses.push_back(misread);
  poses.push_back(truth);

  const CombinedPose c = combineCameraPoses(poses, 0.01);
  EXPECT_EQ(c.used, 3);
  EXPECT_EQ(c.rejected, 1);
  EXPECT_LT((c.X_BaseCamera.translation() - truth.translation()).norm(), 1e-12);
  EXPECT_LT(angleDeg(c.X_BaseCamera, truth), 1e-9);
  EXPECT_NEAR(c.position_spread_m, 0.002, 1e-12);
  EXPECT_NEAR(c.angle_spread_deg, 0.2, 1e-9);

  // One pose alone is itself; with no two within the outlier distance of the median, the one
  // nearest to it stands.
  EXPECT_TRUE(combineCameraPoses({misread}, 0.01).X_BaseCamera.isApprox(misread, 1e-12));
  Eigen::Isometry3d far = truth;
  far.translation() += Eigen::Vector3d(0.1, 0.0, 0.0);
  Eigen::Isometry3d farther = truth;
  farther.translation() += Eigen::Vector3d(0.0, 0.2, 0.0);
  const CombinedPose scattered = combineCameraPoses({far, truth, farther}, 0.01);
  EXPECT_EQ(scattered.used, 1);
  EXPECT_EQ(scattered.rejected, 2);
  EXPECT_TRUE(scattered.X_BaseCamera.isApprox(truth, 1e-12));
  // Two poses apart: the per-axis median is (+0.1, +0.2) off, near neither; the nearer stands.
  const CombinedPose apart = combineCameraPoses({far, farther}, 0.01);
  EXPECT_EQ(apart.used, 1);
  EXPECT_EQ(apart.rejected, 1);
  EXPECT_TRUE(apart.X_BaseCamera.isApprox(farther, 1e-12));

  EXPECT_THROW(combineCameraPoses({}, 0.01), std::invalid_argument);
  EXPECT_THROW(combineCameraPoses({truth}, 0.0), std::invalid_argument);
}

TEST(ArucoCalibration, ConfigRoundTripsAndErrorsNameTheLine) {
  const auto dir = std::filesystem::temp_directory_path() / "laserbt_perception_calib_test";
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "calibration.xml").string();
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(0.41, -0.88, 0.93);
  X.linear() =
      Eigen::AngleAxisd(2.1, Eigen::Vector3d(0.3, -0.5, 0.8).normalized()).toRotationMatrix();
  MarkerSpec spec;
  ASSERT_TRUE(writeCalibration(path, X, &spec, 0.2));
  const Calibration c = loadCalibration(path);
  EXPECT_TRUE(c.X_BaseCamera.isApprox(X, 1e-9));

  const std::string bad = (dir / "bad.xml").string();
  std::ofstream(bad) << "<calibration>\n  <camera_pose x=\"1\" y=\"2\" z=\"3\"/>\n</calibration>\n";
  try {
    loadCalibration(bad);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()),
              bad + ":2: error: <camera_pose> needs a numeric attribute 'qw'");
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace laserbt::perception
