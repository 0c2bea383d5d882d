#include "drivers/sim/dataset.h"

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cmath>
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

// Rows of a CSV file after its header, split into fields.
std::vector<std::vector<std::string>> csvRows(const fs::path& file) {
  std::ifstream in(file);
  std::string line;
  std::getline(in, line);
  std::vector<std::vector<std::string>> rows;
  while (std::getline(in, line)) rows.push_back(csvFields(line));
  return rows;
}

// Two conditions.csv rows of frame i of one seed describe the same scene: surface, lights,
// distractors, placement, spot power and blur (every column but the image and the gain).
void expectSameScene(const std::vector<std::string>& a, const std::vector<std::string>& b,
                     std::size_t i) {
  for (const std::size_t column : {1u, 2u, 3u, 5u, 6u, 7u, 8u, 9u, 10u}) {
    EXPECT_EQ(a.at(column), b.at(column)) << "frame " << i << " column " << column;
  }
}

TEST(Dataset, FlickerAndLightChangesKeepTheScenesAndSayWhatTheyDid) {
  const fs::path steady = freshDir("lights_steady");
  const fs::path changed = freshDir("lights_changed");
  DatasetOptions o = smallOptions(DatasetKind::kHard, 12, 31);
  o.write_depth = false;
  ASSERT_TRUE(writeDataset(o, steady).ok);
  o.flicker = 1.0;
  o.light_changes = 1.0;
  ASSERT_TRUE(writeDataset(o, changed).ok);
  const auto lights0 = csvRows(steady / "lights.csv");
  const auto lights1 = csvRows(changed / "lights.csv");
  const auto cond0 = csvRows(steady / "conditions.csv");
  const auto cond1 = csvRows(changed / "conditions.csv");
  ASSERT_EQ(lights0.size(), 12u);
  ASSERT_EQ(lights1.size(), 12u);
  ASSERT_EQ(cond0.size(), 12u);
  ASSERT_EQ(cond1.size(), 12u);
  for (std::size_t i = 0; i < 12; ++i) {
    ASSERT_EQ(lights0[i].size(), 6u);
    ASSERT_EQ(lights1[i].size(), 6u);
    EXPECT_EQ(lights0[i][0], cond0[i][0]);
    // Shares of 0: steady lamps, the settled gain.
    EXPECT_EQ(std::stod(lights0[i][1]), 0.0);
    EXPECT_EQ(std::stod(lights0[i][5]), 1.0);
    // Shares of 1: every frame flickers and has its gain off.
    const double mains = std::stod(lights1[i][1]);
    EXPECT_TRUE(mains == 50.0 || mains == 60.0) << mains;
    EXPECT_GE(std::stod(lights1[i][2]), 0.2);
    EXPECT_LE(std::stod(lights1[i][2]), 1.0);
    EXPECT_GE(std::stod(lights1[i][3]), 0.02);
    EXPECT_LE(std::stod(lights1[i][3]), 0.033);
    const double factor = std::stod(lights1[i][5]);
    EXPECT_GE(factor, 1.0 / 2.5 - 1e-6);
    EXPECT_LE(factor, 2.5 + 1e-6);
    // The same scene (surface, lights, distractors, placement, spot power, blur)...
    expectSameScene(cond0[i], cond1[i], i);
    // ... taken with the gain off by the factor.
    const double gain0 = std::stod(cond0[i][4]);
    EXPECT_NEAR(std::stod(cond1[i][4]), std::clamp(gain0 * factor, 0.3, 3.0), 1e-4 * gain0)
        << "frame " << i;
  }
  // The easy set has no such frames; shares are shares.
  DatasetOptions easy = smallOptions(DatasetKind::kEasy, 1, 1);
  easy.flicker = 0.5;
  EXPECT_THROW(writeDataset(easy, freshDir("lights_easy")), std::invalid_argument);
  o.flicker = 1.5;
  EXPECT_THROW(writeDataset(o, freshDir("lights_share")), std::invalid_argument);
  o.flicker = 0.0;
  o.light_changes = -0.5;
  EXPECT_THROW(writeDataset(o, freshDir("lights_share")), std::invalid_argument);
}

TEST(Dataset, ExposureTargetDarkensTheCameraNotTheScene) {
  // The rule: gain at most target / (0.85 (ambient + key)); a dim room's gain at its limit stays.
  SceneConditions bright;
  bright.ambient = 0.6;
  bright.key = 0.9;
  bright.exposure = 1.0 / (0.85 * 1.5);  // white paper just below the white level
  SceneConditions dim;
  dim.ambient = 0.1;
  dim.key = 0.2;
  dim.exposure = 2.0;  // the gain limit: 1 / (0.85 * 0.3) would be 3.9
  applyExposureTarget(bright, 0.7);
  applyExposureTarget(dim, 0.7);
  EXPECT_NEAR(bright.exposure, 0.7 / (0.85 * 1.5), 1e-12);
  EXPECT_EQ(dim.exposure, 2.0);
  applyExposureTarget(dim, 0.4);
  EXPECT_NEAR(dim.exposure, 0.4 / (0.85 * 0.3), 1e-12);

  const fs::path full = freshDir("exposure_full");
  const fs::path dark = freshDir("exposure_dark");
  DatasetOptions o = smallOptions(DatasetKind::kHard, 10, 41);
  o.write_depth = false;
  ASSERT_TRUE(writeDataset(o, full).ok);
  o.exposure_target = 0.6;
  ASSERT_TRUE(writeDataset(o, dark).ok);
  const auto cond0 = csvRows(full / "conditions.csv");
  const auto cond1 = csvRows(dark / "conditions.csv");
  ASSERT_EQ(cond0.size(), 10u);
  ASSERT_EQ(cond1.size(), 10u);
  int darker = 0;
  for (std::size_t i = 0; i < 10; ++i) {
    // The same scene and spot...
    expectSameScene(cond0[i], cond1[i], i);
    // ... with the gain the rule gives.
    SceneConditions c;
    c.ambient = std::stod(cond0[i][2]);
    c.key = std::stod(cond0[i][3]);
    c.exposure = std::stod(cond0[i][4]);
    applyExposureTarget(c, 0.6);
    EXPECT_NEAR(std::stod(cond1[i][4]), c.exposure, 1e-4 * c.exposure) << "frame " << i;
    const double ratio = std::stod(cond1[i][4]) / std::stod(cond0[i][4]);
    if (ratio < 0.8) {
      ++darker;
      // Darker pictures: the mean level falls.
      const cv::Mat a = cv::imread((full / cond0[i][0]).string());
      const cv::Mat b = cv::imread((dark / cond1[i][0]).string());
      EXPECT_LT(cv::mean(b)[1], 0.9 * cv::mean(a)[1]) << "frame " << i;
    }
  }
  EXPECT_GE(darker, 2);
  o.exposure_target = 0.1;
  EXPECT_THROW(writeDataset(o, freshDir("exposure_bad")), std::invalid_argument);
  o.exposure_target = 1.2;
  EXPECT_THROW(writeDataset(o, freshDir("exposure_bad")), std::invalid_argument);
}

TEST(Dataset, FlickeringLampsBandTheRowsAsLightsCsvSays) {
  const fs::path steady = freshDir("flicker_steady");
  const fs::path banded = freshDir("flicker_banded");
  DatasetOptions o = smallOptions(DatasetKind::kHard, 16, 41);
  o.write_depth = false;
  ASSERT_TRUE(writeDataset(o, steady).ok);
  o.flicker = 1.0;
  ASSERT_TRUE(writeDataset(o, banded).ok);
  const auto lights = csvRows(banded / "lights.csv");
  const auto cond = csvRows(banded / "conditions.csv");
  ASSERT_EQ(lights.size(), 16u);
  int checked = 0;
  for (std::size_t i = 0; i < lights.size(); ++i) {
    const double gain = std::stod(cond[i][4]);
    std::vector<double> rows;
    const LampFlicker lamps{std::stod(lights[i][1]), std::stod(lights[i][2]),
                            std::stod(lights[i][3]), std::stod(lights[i][4])};
    flickerRowGains(lamps, 0.0, 0.01 * std::max(1.0, gain), 240, rows);
    ASSERT_EQ(rows.size(), 240u);
    const auto [lo, hi] = std::minmax_element(rows.begin(), rows.end());
    const cv::Mat a = cv::imread((steady / lights[i][0]).string(), cv::IMREAD_GRAYSCALE);
    const cv::Mat b = cv::imread((banded / lights[i][0]).string(), cv::IMREAD_GRAYSCALE);
    ASSERT_FALSE(a.empty());
    ASSERT_FALSE(b.empty());
    if (*hi - *lo < 1e-9) {
      // An exposure of a whole number of flicker periods (10 ms at 50 Hz mains) sees no bands.
      EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0) << lights[i][0];
      continue;
    }
    if (*hi - *lo < 0.1) continue;  // bands this weak drown in the image noise
    // Each row's brightness over the steady frame's follows the row's gain.
    std::vector<double> ratio(240), want(240);
    for (int y = 0; y < 240; ++y) {
      ratio[static_cast<std::size_t>(y)] =
          (cv::mean(b.row(y))[0] + 1.0) / (cv::mean(a.row(y))[0] + 1.0);
      want[static_cast<std::size_t>(y)] = rows[static_cast<std::size_t>(y)];
    }
    cv::Mat r(ratio), w(want);
    cv::Mat rc = r - cv::mean(r)[0], wc = w - cv::mean(w)[0];
    const double correlation = rc.dot(wc) / std::sqrt(rc.dot(rc) * wc.dot(wc));
    EXPECT_GT(correlation, 0.9) << lights[i][0] << ": gain " << gain << ", bands " << *lo
                                << ".." << *hi;
    ++checked;
  }
  EXPECT_GE(checked, 2) << "no frame with strong bands: pick another seed";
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
