#include "drivers/sim/dataset.h"

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "apps/csv_file.h"

namespace laserbt::drivers::sim {
namespace {

using laserbt::apps::csvFields;

namespace fs = std::filesystem;

fs::path freshDir(const std::string& name) {
  const fs::path dir = fs::path(::testing::TempDir()) / ("laserbt_sim_" + name);
  fs::remove_all(dir);
  return dir;
}

DatasetOptions smallOptions(DatasetKind kind, int frames, std::uint64_t seed) {
  DatasetOptions o;
  o.kind = kind;
  o.frames = frames;
  o.seed = seed;
  o.intrinsics.width = 320;  // half size keeps the test fast; the format is size-agnostic
  o.intrinsics.height = 240;
  o.intrinsics.fx = o.intrinsics.fy = 307.5;
  o.intrinsics.cx = 160.0;
  o.intrinsics.cy = 120.0;
  return o;
}

std::string readFile(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

TEST(Dataset, LabelsCsvIsWellFormed) {
  const fs::path dir = freshDir("labels");
  const DatasetOptions o = smallOptions(DatasetKind::kNoSpotMix, 10, 5);
  const DatasetResult r = writeDataset(o, dir);
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(r.frames, 10);
  std::ifstream labels(dir / "labels.csv");
  std::string line;
  ASSERT_TRUE(std::getline(labels, line));
  EXPECT_EQ(line, "image,x,y,visible");
  int rows = 0;
  int visible = 0;
  while (std::getline(labels, line)) {
    ++rows;
    const std::vector<std::string> cells = csvFields(line);
    ASSERT_EQ(cells.size(), 4u) << line;
    char expected[16];
    std::snprintf(expected, sizeof(expected), "%06d.png", rows);
    EXPECT_EQ(cells[0], expected);
    ASSERT_TRUE(cells[3] == "0" || cells[3] == "1") << line;
    if (cells[3] == "1") {
      ++visible;
      const double x = std::stod(cells[1]);
      const double y = std::stod(cells[2]);
      EXPECT_GE(x, -0.5);
      EXPECT_LE(x, 319.5);
      EXPECT_GE(y, -0.5);
      EXPECT_LE(y, 239.5);
    } else {
      EXPECT_TRUE(cells[1].empty()) << line;
      EXPECT_TRUE(cells[2].empty()) << line;
    }
    const cv::Mat color = cv::imread((dir / cells[0]).string(), cv::IMREAD_UNCHANGED);
    ASSERT_FALSE(color.empty()) << cells[0];
    EXPECT_EQ(color.type(), CV_8UC3);
    EXPECT_EQ(color.cols, 320);
    const cv::Mat depth = cv::imread((dir / "depth" / cells[0]).string(), cv::IMREAD_UNCHANGED);
    ASSERT_FALSE(depth.empty()) << cells[0];
    EXPECT_EQ(depth.type(), CV_16UC1);
    EXPECT_EQ(depth.rows, 240);
    // Depth is millimetres: the table top is 0.9 .. 2 m from the pole camera.
    const std::uint16_t centre = depth.at<std::uint16_t>(120, 160);
    if (centre != 0) {
      EXPECT_GT(centre, 600);
      EXPECT_LT(centre, 2500);
    }
  }
  EXPECT_EQ(rows, 10);
  EXPECT_EQ(visible, r.with_spot);
  EXPECT_TRUE(fs::exists(dir / "conditions.csv"));
}

TEST(Dataset, SameSeedSameBytesDifferentSeedDifferent) {
  const fs::path a = freshDir("seed_a");
  const fs::path b = freshDir("seed_b");
  const fs::path c = freshDir("seed_c");
  DatasetOptions o = smallOptions(DatasetKind::kHard, 2, 77);
  o.write_depth = false;
  ASSERT_TRUE(writeDataset(o, a).ok);
  ASSERT_TRUE(writeDataset(o, b).ok);
  o.seed = 78;
  ASSERT_TRUE(writeDataset(o, c).ok);
  EXPECT_FALSE(fs::exists(a / "depth" / "000001.png"));
  for (const char* name : {"000001.png", "000002.png", "labels.csv"}) {
    EXPECT_EQ(readFile(a / name), readFile(b / name)) << name;
  }
  EXPECT_NE(readFile(a / "000001.png"), readFile(c / "000001.png"));
}

TEST(Dataset, FrameDependsOnlyOnSeedAndIndex) {
  const fs::path a = freshDir("index_a");
  const fs::path b = freshDir("index_b");
  DatasetOptions o = smallOptions(DatasetKind::kEasy, 1, 9);
  o.write_depth = false;
  ASSERT_TRUE(writeDataset(o, a).ok);
  o.frames = 3;
  ASSERT_TRUE(writeDataset(o, b).ok);
  EXPECT_EQ(readFile(a / "000001.png"), readFile(b / "000001.png"));
}

TEST(Dataset, HardConditionsMixEverythingWithDistractorsWithoutSpot) {
  std::mt19937_64 rng(123);
  std::map<SpotPlacement, int> placements;
  std::map<Surface, int> surfaces;
  int dim = 0, bright = 0, blur = 0, leds = 0, red = 0;
  const int n = 4000;
  for (int i = 0; i < n; ++i) {
    const SceneConditions c = sampleConditions(DatasetKind::kHard, 0.2, rng);
    ++placements[c.placement];
    ++surfaces[c.surface];
    dim += c.exposure > 1.0 ? 1 : 0;
    bright += c.ambient >= 0.5 ? 1 : 0;
    blur += c.blur_length > 0.0 ? 1 : 0;
    leds += c.leds > 0 ? 1 : 0;
    red += c.red_objects > 0 ? 1 : 0;
    if (c.placement == SpotPlacement::kOff) {
      EXPECT_GT(c.red_objects + c.glossy_objects + c.leds, 0) << "no distractor in frame " << i;
    }
  }
  const double off = static_cast<double>(placements[SpotPlacement::kOff]) / n;
  EXPECT_GT(off, 0.17);
  EXPECT_LT(off, 0.23);
  for (SpotPlacement p : {SpotPlacement::kTable, SpotPlacement::kObject, SpotPlacement::kEdge,
                          SpotPlacement::kOccluded, SpotPlacement::kKeyboard}) {
    EXPECT_GT(placements[p], n / 20) << toString(p);
  }
  EXPECT_EQ(surfaces.size(), 7u);
  EXPECT_GT(dim, n / 5);
  EXPECT_GT(bright, n / 5);
  EXPECT_GT(blur, n / 5);
  EXPECT_GT(leds, n / 5);
  EXPECT_GT(red, n / 3);
  // The no-spot mix is half without a spot; easy sets always have one.
  int mix_off = 0;
  for (int i = 0; i < 1000; ++i) {
    mix_off += sampleConditions(DatasetKind::kNoSpotMix, 0.2, rng).placement == SpotPlacement::kOff
                   ? 1
                   : 0;
    EXPECT_NE(sampleConditions(DatasetKind::kEasy, 0.2, rng).placement, SpotPlacement::kOff);
  }
  EXPECT_GT(mix_off, 440);
  EXPECT_LT(mix_off, 560);
}

TEST(Dataset, RenderedSpotPlacementsAreVisible) {
  CameraParams camera;
  camera.intrinsics = smallOptions(DatasetKind::kHard, 0, 0).intrinsics;
  CameraRenderer renderer(camera);
  std::mt19937_64 rng(31);
  int visible = 0;
  int wanted = 0;
  for (SpotPlacement p : {SpotPlacement::kTable, SpotPlacement::kObject, SpotPlacement::kEdge,
                          SpotPlacement::kOccluded, SpotPlacement::kKeyboard}) {
    for (int i = 0; i < 3; ++i) {
      SceneConditions c = sampleConditions(DatasetKind::kHard, 0.0, rng);
      c.placement = p;
      const RenderedFrame f = renderConditions(c, renderer, rng);
      ++wanted;
      visible += f.spot.visible ? 1 : 0;
    }
  }
  EXPECT_GE(visible, wanted - 1);
  SceneConditions off;
  off.placement = SpotPlacement::kOff;
  EXPECT_FALSE(renderConditions(off, renderer, rng).spot.visible);
}

// A spot in view but too faint to change the image is labelled "no spot"; the threshold
// decides, and the count of such frames is reported.
TEST(Dataset, SpotsBelowTheContrastThresholdAreLabelledWithoutSpot) {
  DatasetOptions o = smallOptions(DatasetKind::kHard, 12, 17);
  o.write_depth = false;
  const fs::path all_dir = freshDir("contrast_all");
  const DatasetResult all = writeDataset(o, all_dir);
  ASSERT_TRUE(all.ok) << all.error;
  o.min_spot_contrast = 0.0;
  const DatasetResult geometric = writeDataset(o, freshDir("contrast_zero"));
  o.min_spot_contrast = 1e9;
  const DatasetResult none = writeDataset(o, freshDir("contrast_none"));
  ASSERT_TRUE(geometric.ok && none.ok);
  EXPECT_EQ(geometric.unrecorded, 0);
  EXPECT_GT(geometric.with_spot, 0);
  EXPECT_EQ(none.with_spot, 0);
  EXPECT_EQ(none.unrecorded, geometric.with_spot);
  EXPECT_EQ(all.with_spot + all.unrecorded, geometric.with_spot);
  // conditions.csv carries each frame's contrast.
  std::ifstream conditions(all_dir / "conditions.csv");
  std::string header;
  ASSERT_TRUE(std::getline(conditions, header));
  EXPECT_EQ(header.substr(header.rfind(',') + 1), "spot_contrast");
  o.min_spot_contrast = -1.0;
  EXPECT_THROW(writeDataset(o, freshDir("contrast_bad")), std::invalid_argument);
}

TEST(Dataset, ParseKindAcceptsTheThreeNames) {
  EXPECT_EQ(parseDatasetKind("easy"), DatasetKind::kEasy);
  EXPECT_EQ(parseDatasetKind("hard"), DatasetKind::kHard);
  EXPECT_EQ(parseDatasetKind("no_spot_mix"), DatasetKind::kNoSpotMix);
  try {
    parseDatasetKind("medium");
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()),
              "unknown dataset set 'medium' (known: easy, hard, no_spot_mix)");
  }
}

TEST(Dataset, RejectsNegativeFramesAndBadFraction) {
  DatasetOptions o;
  o.frames = -1;
  try {
    writeDataset(o, freshDir("neg"));
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), "writeDataset: frames must be >= 0, got -1");
  }
  o.frames = 1;
  o.hard_no_spot_fraction = 1.5;
  EXPECT_THROW(writeDataset(o, freshDir("frac")), std::invalid_argument);
}

TEST(Dataset, UnwritableDirectoryIsReportedNotThrown) {
  const fs::path dir = freshDir("file");
  fs::create_directories(dir);
  { std::ofstream(dir / "plain_file") << "x"; }
  const DatasetResult r =
      writeDataset(smallOptions(DatasetKind::kEasy, 1, 1), dir / "plain_file" / "sub");
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("plain_file"), std::string::npos) << r.error;
}

}  // namespace
}  // namespace laserbt::drivers::sim
