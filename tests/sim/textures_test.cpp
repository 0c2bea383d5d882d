#include "drivers/sim/textures.h"

#include <gtest/gtest.h>
#include <opencv2/aruco.hpp>

#include <random>
#include <stdexcept>
#include <string>

#include "drivers/sim/camera_renderer.h"
#include "drivers/sim/reference_scene.h"

namespace laserbt::drivers::sim {
namespace {

TEST(ArucoTexture, RenderedMarkerIsDetectedWhereItsCornersProject) {
  ReferenceSceneOptions options;
  options.objects = false;
  Scene scene = makeReferenceScene(options);
  Eigen::Isometry3d X_BaseMarker = Eigen::Isometry3d::Identity();
  X_BaseMarker.linear() = Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  X_BaseMarker.translation() = Eigen::Vector3d(0.45, 0.0, 0.001);
  const double side = 0.10;
  addArucoMarker(scene, X_BaseMarker, side, cv::aruco::DICT_4X4_50, 7);
  CameraRenderer renderer(CameraParams{});
  std::mt19937_64 rng(21);
  const RenderedFrame f = renderer.render(scene, std::nullopt, rng);
  const cv::Mat image(f.frame.color.height, f.frame.color.width, CV_8UC3,
                      const_cast<std::uint8_t*>(f.frame.color.bgr.data()));
  std::vector<int> ids;
  std::vector<std::vector<cv::Point2f>> corners;
  cv::Ptr<cv::aruco::DetectorParameters> params = cv::aruco::DetectorParameters::create();
  params->cornerRefinementMethod = cv::aruco::CORNER_REFINE_SUBPIX;
  std::vector<std::vector<cv::Point2f>> rejected;
  cv::aruco::detectMarkers(image, cv::aruco::getPredefinedDictionary(cv::aruco::DICT_4X4_50),
                           corners, ids, params, rejected);
  ASSERT_EQ(ids.size(), 1u);
  EXPECT_EQ(ids[0], 7);
  // OpenCV's marker frame: corners top-left, top-right, bottom-right, bottom-left.
  const double h = side / 2.0;
  const Eigen::Vector3d local[4] = {{-h, h, 0}, {h, h, 0}, {h, -h, 0}, {-h, -h, 0}};
  for (int i = 0; i < 4; ++i) {
    const auto px = renderer.project(X_BaseMarker * local[i]);
    ASSERT_TRUE(px.has_value());
    EXPECT_NEAR(corners[0][static_cast<std::size_t>(i)].x, px->x(), 0.5) << "corner " << i;
    EXPECT_NEAR(corners[0][static_cast<std::size_t>(i)].y, px->y(), 0.5) << "corner " << i;
  }
}

TEST(ArucoTexture, ImageHasBorderQuietZoneAndSize) {
  const TextureImage img = makeArucoImage(cv::aruco::DICT_4X4_50, 0, 10, 1);
  EXPECT_EQ(img.width, (4 + 2 + 2) * 10);
  EXPECT_EQ(img.height, img.width);
  EXPECT_EQ(img.rgb[0], 255);                        // quiet zone is white
  EXPECT_EQ(img.rgb[3 * (10 * img.width + 10)], 0);  // marker border is black
}

TEST(ArucoTexture, RejectsUnknownDictionaryAndId) {
  try {
    makeArucoImage(99, 0);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("unknown ArUco dictionary 99"), std::string::npos)
        << e.what();
  }
  try {
    makeArucoImage(cv::aruco::DICT_4X4_50, 50);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("marker id 50 is outside dictionary 0 (0..49)"),
              std::string::npos)
        << e.what();
  }
}

TEST(KeyboardPrint, PaperDefaultHasTheTenButtonsOnTheSheet) {
  const KeyboardPrint print = KeyboardPrint::paperDefault();
  ASSERT_EQ(print.buttons.size(), 10u);
  EXPECT_EQ(print.buttons[0].label, "+x");
  EXPECT_EQ(print.buttons[9].label, "close");
  for (const PrintedButton& b : print.buttons) {
    EXPECT_DOUBLE_EQ(b.size.x(), 0.105);
    EXPECT_DOUBLE_EQ(b.size.y(), 0.099);
  }
  const TextureImage img = makeKeyboardImage(print);
  EXPECT_EQ(img.width, 375);   // 0.25 m at 1500 px/m
  EXPECT_EQ(img.height, 795);  // 0.53 m
  // Paper is white and button outlines are dark: the top-left button's outline crosses the
  // sheet's vertical centre line (x = 0) between two buttons.
  const auto lum = [&](int x, int y) {
    return img.rgb[3 * (static_cast<std::size_t>(y) * img.width + x)];
  };
  EXPECT_GT(lum(5, 5), 200);
  int dark = 0;
  for (int x = 180; x < 196; ++x) dark += lum(x, 400) < 100 ? 1 : 0;
  EXPECT_GE(dark, 2);
}

TEST(KeyboardPrint, ButtonOffTheSheetThrowsNamingIt) {
  KeyboardPrint print;
  print.sheet_size = {0.2, 0.2};
  PrintedButton b;
  b.label = "far";
  b.center = {0.15, 0.0};
  print.buttons.push_back(b);
  try {
    makeKeyboardImage(print);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("button 'far'"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace laserbt::drivers::sim
