#include "apps/demo/camera_strip.h"

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include <chrono>
#include <filesystem>
#include <random>
#include <stdexcept>
#include <string>

#include "drivers/sim/world/sim_world.h"
#include "drivers/sim/world/world_file.h"
#include "tests/sim_world/fake_gantry.h"

namespace laserbt::apps::demo {
namespace {

namespace fs = std::filesystem;
namespace world = drivers::sim::world;

fs::path scratchDir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("laserbt_camera_strip_test_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

/// A uniform grey image with a little seeded noise.
drivers::ColorImage greyImage(int width, int height, std::mt19937& rng) {
  drivers::ColorImage image;
  image.width = width;
  image.height = height;
  image.bgr.resize(3u * width * height);
  std::uniform_int_distribution<int> noise(100, 110);
  for (auto& b : image.bgr) b = static_cast<std::uint8_t>(noise(rng));
  return image;
}

TEST(CameraStrip, TilesFramesInRowsWithCaptionsAndDetections) {
  std::mt19937 rng(5);
  std::vector<StripTile> tiles;
  for (int i = 0; i < 5; ++i) {
    StripTile t;
    t.image = greyImage(64, 48, rng);
    t.caption = "tile " + std::to_string(i);
    tiles.push_back(std::move(t));
  }
  tiles[0].detected = Eigen::Vector2d(32, 24);
  tiles[0].truth = Eigen::Vector2d(32, 24);
  tiles[0].confidence = 0.9;
  const fs::path png = scratchDir("grid") / "strip.png";
  StripParams p;
  p.columns = 2;
  p.tile_width = 128;
  p.caption_height = 34;
  writeCameraStrip(tiles, png, p);

  const cv::Mat strip = cv::imread(png.string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(strip.empty());
  const int gap = 4, frame_h = 96, tile_h = frame_h + 34;
  EXPECT_EQ(strip.cols, 2 * 128 + 3 * gap);
  EXPECT_EQ(strip.rows, 3 * tile_h + 4 * gap);
  // The detection circle (radius 10 px around the scaled spot (64, 48) of tile 0) is green.
  const cv::Vec3b on_circle = strip.at<cv::Vec3b>(gap + 48, gap + 64 + 10);
  EXPECT_GT(on_circle[1], 150);
  EXPECT_LT(on_circle[2], 100);
  // Tile 1 has no detection: the same place there is the grey frame.
  const cv::Vec3b plain = strip.at<cv::Vec3b>(gap + 48, 2 * gap + 128 + 64 + 10);
  EXPECT_NEAR(plain[1], 105, 8);
  // The sixth cell of the grid stays background.
  const cv::Vec3b empty = strip.at<cv::Vec3b>(2 * (tile_h + gap) + gap + 10, 2 * gap + 128 + 10);
  EXPECT_EQ(empty, cv::Vec3b(40, 40, 40));
}

TEST(CameraStrip, DetectionSummarySaysWhatWasFound) {
  StripTile t;
  EXPECT_EQ(detectionSummary(t, 8), "no spot (none in view)");
  t.truth = Eigen::Vector2d(100, 100);
  EXPECT_EQ(detectionSummary(t, 8), "no spot (missed)");
  t.detected = Eigen::Vector2d(103, 104);
  t.confidence = 0.934;
  EXPECT_EQ(detectionSummary(t, 8), "spot 0.93, 5.0 px off");
  t.detected = Eigen::Vector2d(130, 140);
  EXPECT_EQ(detectionSummary(t, 8), "spot 0.93, 50.0 px off (wrong)");
  t.truth.reset();
  EXPECT_EQ(detectionSummary(t, 8), "spot 0.93 (none in view)");
}

TEST(CameraStrip, RejectsNoTilesBadImagesAndBadParams) {
  const fs::path png = scratchDir("errors") / "strip.png";
  try {
    writeCameraStrip({}, png);
    FAIL() << "no tiles accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "camera strip: no tiles to write");
  }
  std::mt19937 rng(1);
  std::vector<StripTile> tiles(2);
  tiles[0].image = greyImage(8, 6, rng);
  tiles[1].image = greyImage(8, 6, rng);
  tiles[1].image.bgr.pop_back();
  try {
    writeCameraStrip(tiles, png);
    FAIL() << "short buffer accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(),
                 "camera strip: tile 1 has a 8x6 image with 143 bytes (expected 3 * width * "
                 "height, both > 0)");
  }
  tiles.pop_back();
  StripParams p;
  p.columns = 0;
  try {
    writeCameraStrip(tiles, png, p);
    FAIL() << "zero columns accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "camera strip: columns must be > 0, got 0");
  }
  EXPECT_FALSE(fs::exists(png));
}

TEST(CameraStrip, UnwritablePathIsNamed) {
  std::mt19937 rng(2);
  std::vector<StripTile> tiles(1);
  tiles[0].image = greyImage(8, 6, rng);
  const fs::path png = scratchDir("unwritable") / "no_such_folder" / "strip.png";
  try {
    writeCameraStrip(tiles, png);
    FAIL() << "wrote into a missing folder";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("camera strip: cannot write '" + png.string() + "'"),
              std::string::npos)
        << e.what();
  }
}

TEST(CameraSnapshotter, RendersTheWorldAndFindsTheSpotWhereTheLaserRests) {
  world::WorldDescription description = world::loadWorldFile(LASERBT_REFERENCE_WORLD);
  world::SimWorldParams params;
  params.seed = 3;
  params.arm = world::testing::gantryParams({0.05, 0.0, 0.5, 0.0, 0.0, 0.0});
  world::SimWorld sim(description, params, world::testing::gantryGeometry);
  const Eigen::Vector3d on_table(0.55, 0.15, 0.0);
  sim.user().turnTo(world::UserTarget::toward(on_table), sim.clock().now());
  for (int i = 0; i < 300; ++i) sim.step(std::chrono::milliseconds(10));  // turn over, at rest
  ASSERT_TRUE(sim.laserHit().spot());

  CameraSnapshotter camera(sim.cameraParams(), 11);
  StripTile tile = camera.snapshot(sim, "on the table");
  EXPECT_EQ(tile.caption, "on the table");
  EXPECT_EQ(tile.image.width, sim.cameraParams().intrinsics.width);
  ASSERT_TRUE(tile.truth.has_value());
  const auto projected = sim.project(sim.laserHit().point);
  ASSERT_TRUE(projected.has_value());
  EXPECT_LT((*tile.truth - *projected).norm(), 1.0);
  ASSERT_TRUE(tile.detected.has_value());
  EXPECT_LT((*tile.detected - *tile.truth).norm(), 8.0);
  EXPECT_GT(tile.confidence, 0.5);

  // Looking away: no spot to see and none reported.
  sim.user().turnTo(world::UserTarget::lookAway(), sim.clock().now());
  for (int i = 0; i < 300; ++i) sim.step(std::chrono::milliseconds(10));
  ASSERT_FALSE(sim.laserHit().spot());
  tile = camera.snapshot(sim, "away");
  EXPECT_FALSE(tile.truth.has_value());
  EXPECT_FALSE(tile.detected.has_value());
}

}  // namespace
}  // namespace laserbt::apps::demo
