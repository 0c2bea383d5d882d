#include "drivers/sim/world/dwell_clips.h"

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "apps/csv_file.h"
#include "tests/error_message.h"
#include "tests/scratch_dir.h"

namespace laserbt::drivers::sim::world {
namespace {

using laserbt::apps::csvFields;

namespace fs = std::filesystem;
using test_support::errorOf;
using test_support::ScratchDir;

/// Rows of a CSV file without its header, split into fields.
std::vector<std::vector<std::string>> rows(const fs::path& p) {
  std::ifstream in(p);
  std::string line;
  std::getline(in, line);
  std::vector<std::vector<std::string>> out;
  while (std::getline(in, line)) out.push_back(csvFields(line));
  return out;
}

std::string readFile(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

/// Half-size images keep the test fast (the format does not depend on the size); an office
/// scene on wood without distractors, the user pointing at the table.
ClipSetOptions plainOptions(int clips, int frames) {
  ClipSetOptions o;
  o.clips = clips;
  o.frames_per_clip = frames;
  o.seed = 11;
  o.intrinsics.width = 320;
  o.intrinsics.height = 240;
  o.intrinsics.fx = o.intrinsics.fy = 307.5;
  o.intrinsics.cx = 160.0;
  o.intrinsics.cy = 120.0;
  SceneConditions c;
  c.surface = Surface::kWood;
  c.placement = SpotPlacement::kTable;
  o.conditions = c;
  return o;
}

struct Clip {
  std::string first_image;
  int frames = 0;
  double fps = 0.0;
  bool spot = false;
  double arrive_s = 0.0;
  Eigen::Vector2d target_px{0.0, 0.0};  // the target projected with the clip's camera
};

std::vector<Clip> readClipRows(const fs::path& dir, const CameraIntrinsics& in) {
  std::vector<Clip> out;
  for (const auto& r : rows(dir / "clips.csv")) {
    EXPECT_EQ(r.size(), 20u);
    if (r.size() != 20u) continue;
    Clip c;
    c.first_image = r[1];
    c.frames = std::stoi(r[2]);
    c.fps = std::stod(r[3]);
    c.spot = r[4] == "1";
    c.arrive_s = std::stod(r[5]);
    const Eigen::Vector3d target(std::stod(r[6]), std::stod(r[7]), std::stod(r[8]));
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.translation() = Eigen::Vector3d(std::stod(r[9]), std::stod(r[10]), std::stod(r[11]));
    X.linear() =
        Eigen::Quaterniond(std::stod(r[12]), std::stod(r[13]), std::stod(r[14]), std::stod(r[15]))
            .toRotationMatrix();
    const Eigen::Vector3d p = X.inverse() * target;
    c.target_px = Eigen::Vector2d(in.fx * p.x() / p.z() + in.cx, in.fy * p.y() / p.z() + in.cy);
    out.push_back(c);
  }
  return out;
}

struct LabelRow {
  bool visible = false;
  Eigen::Vector2d px{0.0, 0.0};
};

std::vector<LabelRow> readLabelRows(const fs::path& dir) {
  std::vector<LabelRow> out;
  for (const auto& r : rows(dir / "labels.csv")) {
    LabelRow l;
    l.visible = r.at(3) == "1";
    if (l.visible) l.px = Eigen::Vector2d(std::stod(r.at(1)), std::stod(r.at(2)));
    out.push_back(l);
  }
  return out;
}

TEST(DwellClips, UserTurnsToTheTargetAndRestsTheSpotThere) {
  const ScratchDir dir;
  const ClipSetOptions o = plainOptions(2, 45);
  const ClipSetResult r = writeClipSet(o, dir.path());
  ASSERT_TRUE(r.frames.ok) << r.frames.error;
  EXPECT_EQ(r.clips, 2);
  EXPECT_EQ(r.spot_clips, 2);
  EXPECT_EQ(r.frames.frames, 90);
  EXPECT_TRUE(fs::exists(dir.path() / "000090.png"));
  EXPECT_TRUE(fs::exists(dir.path() / "depth" / "000090.png"));
  const std::vector<Clip> clips = readClipRows(dir.path(), o.intrinsics);
  const std::vector<LabelRow> labels = readLabelRows(dir.path());
  ASSERT_EQ(clips.size(), 2u);
  ASSERT_EQ(labels.size(), 90u);
  EXPECT_EQ(clips[0].first_image, "000001.png");
  EXPECT_EQ(clips[1].first_image, "000046.png");
  for (std::size_t k = 0; k < clips.size(); ++k) {
    const Clip& c = clips[k];
    EXPECT_TRUE(c.spot);
    EXPECT_EQ(c.frames, 45);
    EXPECT_DOUBLE_EQ(c.fps, 30.0);
    // Held 0.2 s, then a turn of at least the shortest turn (0.35 s).
    EXPECT_GE(c.arrive_s, 0.2 + 0.35 - 1e-9);
    EXPECT_LT(c.arrive_s, 1.2);
    int resting = 0, after_arrival = 0;
    for (int j = 0; j < c.frames; ++j) {
      const LabelRow& l = labels[k * 45 + static_cast<std::size_t>(j)];
      const double t = j / c.fps;
      after_arrival += t >= c.arrive_s ? 1 : 0;
      if (!l.visible) continue;
      const double off = (l.px - c.target_px).norm();
      if (t < 0.2) {
        // The start point is 8 to 20 cm from the target: far from it in the image.
        EXPECT_GT(off, 10.0) << "clip " << k << " frame " << j;
      }
      if (t >= c.arrive_s) {
        // Resting: only the tremor (3 mrad, about 2 mm here, under 1 px at this size).
        EXPECT_LT(off, 2.0) << "clip " << k << " frame " << j;
        ++resting;
      }
    }
    // A plain scene: every resting frame shows the spot.
    EXPECT_EQ(resting, after_arrival) << "clip " << k;
  }
}

TEST(DwellClips, LaserOffClipsShowNoSpotWhileTheDistractorsStay) {
  const ScratchDir dir;
  ClipSetOptions o = plainOptions(1, 12);
  o.conditions->placement = SpotPlacement::kOff;
  o.conditions->leds = 3;
  const ClipSetResult r = writeClipSet(o, dir.path());
  ASSERT_TRUE(r.frames.ok) << r.frames.error;
  EXPECT_EQ(r.clips, 1);
  EXPECT_EQ(r.spot_clips, 0);
  EXPECT_EQ(r.frames.with_spot, 0);
  const auto clips = rows(dir.path() / "clips.csv");
  ASSERT_EQ(clips.size(), 1u);
  EXPECT_EQ(clips[0].at(4), "0");
  for (const LabelRow& l : readLabelRows(dir.path())) EXPECT_FALSE(l.visible);
  for (const auto& c : rows(dir.path() / "conditions.csv")) {
    EXPECT_EQ(c.at(8), "off");
    EXPECT_EQ(c.at(7), "3");
  }
}

/// Brightest channel sum in the 5x5 window around `px` of image `name` in `dir`.
int peakAround(const fs::path& dir, const std::string& name, const Eigen::Vector2d& px) {
  const cv::Mat img = cv::imread((dir / name).string(), cv::IMREAD_COLOR);
  EXPECT_FALSE(img.empty()) << name;
  int best = 0;
  for (int dy = -2; dy <= 2; ++dy) {
    for (int dx = -2; dx <= 2; ++dx) {
      const int x = static_cast<int>(std::lround(px.x())) + dx;
      const int y = static_cast<int>(std::lround(px.y())) + dy;
      if (x < 0 || y < 0 || x >= img.cols || y >= img.rows) continue;
      const cv::Vec3b v = img.at<cv::Vec3b>(y, x);
      best = std::max(best, v[0] + v[1] + v[2]);
    }
  }
  return best;
}

TEST(DwellClips, ChangingLedsBlinkOrPulseInTheSameScenes) {
  const ScratchDir dir;
  ClipSetOptions o = plainOptions(1, 90);
  o.conditions->placement = SpotPlacement::kOff;
  o.conditions->leds = 4;
  ASSERT_TRUE(writeClipSet(o, dir.path() / "steady").frames.ok);
  o.changing_leds = 1.0;
  ASSERT_TRUE(writeClipSet(o, dir.path() / "changing").frames.ok);
  // The same scene, camera and labels: only the LEDs' light differs.
  for (const char* f : {"labels.csv", "clips.csv", "conditions.csv"}) {
    EXPECT_EQ(readFile(dir.path() / "steady" / f), readFile(dir.path() / "changing" / f)) << f;
  }
  const auto steady = rows(dir.path() / "steady" / "leds.csv");
  const auto changing = rows(dir.path() / "changing" / "leds.csv");
  ASSERT_EQ(steady.size(), 4u);
  ASSERT_EQ(changing.size(), 4u);
  const auto clip = rows(dir.path() / "changing" / "clips.csv").at(0);
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(std::stod(clip[9]), std::stod(clip[10]), std::stod(clip[11]));
  X.linear() = Eigen::Quaterniond(std::stod(clip[12]), std::stod(clip[13]), std::stod(clip[14]),
                                  std::stod(clip[15]))
                   .toRotationMatrix();
  int checked = 0;
  for (std::size_t i = 0; i < 4; ++i) {
    const auto& s = steady[i];
    const auto& c = changing[i];
    ASSERT_EQ(s.size(), 9u);
    ASSERT_EQ(c.size(), 9u);
    EXPECT_EQ(s[0], "1");
    EXPECT_EQ(s[4], "steady");
    for (int f = 1; f <= 3; ++f) EXPECT_EQ(s[f], c[f]) << "LED " << i << " field " << f;
    ASSERT_TRUE(c[4] == "blink" || c[4] == "pulse") << c[4];
    const double period = std::stod(c[5]), on_share = std::stod(c[6]), floor = std::stod(c[7]),
                 phase = std::stod(c[8]);
    EXPECT_GE(period, c[4] == "blink" ? 0.4 : 1.5);
    EXPECT_LE(period, c[4] == "blink" ? 3.0 : 5.0);
    if (c[4] == "blink") {
      EXPECT_GE(on_share, 0.2);
      EXPECT_LE(on_share, 0.8);
    } else {
      EXPECT_GE(floor, 0.0);
      EXPECT_LE(floor, 0.3);
    }
    // Where the LED is in view, its pixels follow the pattern: the frame where the pattern is
    // brightest against the one where it is darkest, while the steady set keeps both alike.
    const Eigen::Vector3d p =
        X.inverse() * Eigen::Vector3d(std::stod(c[1]), std::stod(c[2]), std::stod(c[3]));
    const Eigen::Vector2d px(o.intrinsics.fx * p.x() / p.z() + o.intrinsics.cx,
                             o.intrinsics.fy * p.y() / p.z() + o.intrinsics.cy);
    if (p.z() <= 0.0 || px.x() < 3 || px.y() < 3 || px.x() > o.intrinsics.width - 4 ||
        px.y() > o.intrinsics.height - 4) {
      continue;
    }
    const auto level = [&](int j) {
      const double cycle = j / 30.0 / period + phase;
      const double f = cycle - std::floor(cycle);
      return c[4] == "blink" ? (f < on_share ? 1.0 : 0.0)
                             : floor + (1.0 - floor) * 0.5 * (1.0 - std::cos(2.0 * M_PI * f));
    };
    int bright = 0, dark = 0;
    for (int j = 1; j < 90; ++j) {
      if (level(j) > level(bright)) bright = j;
      if (level(j) < level(dark)) dark = j;
    }
    if (level(bright) - level(dark) < 0.5) continue;  // a slow pattern that hardly changed
    const auto name = [](int j) {
      char b[16];
      std::snprintf(b, sizeof b, "%06d.png", j + 1);
      return std::string(b);
    };
    const int lit = peakAround(dir.path() / "changing", name(bright), px);
    const int unlit = peakAround(dir.path() / "changing", name(dark), px);
    EXPECT_GT(lit, unlit + 60) << "LED " << i << " at " << px.transpose();
    EXPECT_NEAR(peakAround(dir.path() / "steady", name(bright), px),
                peakAround(dir.path() / "steady", name(dark), px), 30)
        << "LED " << i;
    ++checked;
  }
  EXPECT_GE(checked, 1) << "no LED in view changed: draw another seed";
}

/// Centre [px] of where two images of a folder pair differ by more than 30 levels (channel
/// sum), and how many pixels that is.
std::pair<Eigen::Vector2d, int> differenceCentre(const fs::path& a, const fs::path& b) {
  const cv::Mat x = cv::imread(a.string(), cv::IMREAD_COLOR);
  const cv::Mat y = cv::imread(b.string(), cv::IMREAD_COLOR);
  EXPECT_FALSE(x.empty() || y.empty()) << a << " " << b;
  Eigen::Vector2d sum(0.0, 0.0);
  int n = 0;
  for (int r = 0; r < x.rows; ++r) {
    for (int c = 0; c < x.cols; ++c) {
      const cv::Vec3b p = x.at<cv::Vec3b>(r, c);
      const cv::Vec3b q = y.at<cv::Vec3b>(r, c);
      const int d = std::abs(p[0] - q[0]) + std::abs(p[1] - q[1]) + std::abs(p[2] - q[2]);
      if (d > 30) {
        sum += Eigen::Vector2d(c, r);
        ++n;
      }
    }
  }
  return {n > 0 ? Eigen::Vector2d(sum / n) : sum, n};
}

TEST(DwellClips, MovingObjectsCrossTheTableAndStop) {
  const ScratchDir dir;
  ClipSetOptions o = plainOptions(1, 90);
  o.conditions->placement = SpotPlacement::kOff;
  ASSERT_TRUE(writeClipSet(o, dir.path() / "still").frames.ok);
  o.moving_objects = 1;
  ASSERT_TRUE(writeClipSet(o, dir.path() / "moving").frames.ok);
  for (const char* f : {"labels.csv", "clips.csv", "conditions.csv", "leds.csv"}) {
    EXPECT_EQ(readFile(dir.path() / "still" / f), readFile(dir.path() / "moving" / f)) << f;
  }
  EXPECT_TRUE(rows(dir.path() / "still" / "moving.csv").empty());
  const auto movers = rows(dir.path() / "moving" / "moving.csv");
  ASSERT_EQ(movers.size(), 1u);
  const auto& m = movers[0];
  ASSERT_EQ(m.size(), 8u);
  EXPECT_EQ(m[0], "1");
  EXPECT_TRUE(m[1] == "red_ball" || m[1] == "red_box" || m[1] == "glossy_can" || m[1] == "hand")
      << m[1];
  const double speed = std::hypot(std::stod(m[5]), std::stod(m[6]));
  EXPECT_GE(speed, 0.05);
  EXPECT_LE(speed, 0.3);
  const double stop_s = std::stod(m[7]);
  EXPECT_GE(stop_s, 0.5);
  EXPECT_LE(stop_s, 4.5);
  // Where the two sets differ is the object (the frames are otherwise the same, noise and all):
  // it moves while it moves, and stays put once stopped.
  const auto at = [&](int j) {
    char b[16];
    std::snprintf(b, sizeof b, "%06d.png", j + 1);
    return differenceCentre(dir.path() / "still" / b, dir.path() / "moving" / b);
  };
  const auto [first, first_n] = at(0);
  const auto [half, half_n] = at(14);  // 0.47 s: moved 2.3 cm or more, some 6 px here
  ASSERT_GT(first_n, 20) << "the object is not in view";
  ASSERT_GT(half_n, 20);
  EXPECT_GT((half - first).norm(), 4.0);
  ASSERT_LT(stop_s, 2.6) << "this seed's object moves to the end: the test wants one that stops";
  const auto [late, late_n] = at(80);
  const auto [later, later_n] = at(89);
  ASSERT_GT(late_n, 20);
  EXPECT_LT((later - late).norm(), 0.5);
}

/// Mean level (channel sum) of every row of image `j` (0-based) of `dir`.
std::vector<double> rowMeans(const fs::path& dir, int j) {
  char b[16];
  std::snprintf(b, sizeof b, "%06d.png", j + 1);
  const cv::Mat img = cv::imread((dir / b).string(), cv::IMREAD_COLOR);
  EXPECT_FALSE(img.empty()) << dir / b;
  std::vector<double> out(static_cast<std::size_t>(img.rows), 0.0);
  for (int r = 0; r < img.rows; ++r) {
    for (int c = 0; c < img.cols; ++c) {
      const cv::Vec3b p = img.at<cv::Vec3b>(r, c);
      out[static_cast<std::size_t>(r)] += (p[0] + p[1] + p[2]) / static_cast<double>(img.cols);
    }
  }
  return out;
}

double correlation(const std::vector<double>& a, const std::vector<double>& b) {
  const double n = static_cast<double>(a.size());
  double ma = 0.0, mb = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) ma += a[i] / n, mb += b[i] / n;
  double ab = 0.0, aa = 0.0, bb = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    ab += (a[i] - ma) * (b[i] - mb);
    aa += (a[i] - ma) * (a[i] - ma);
    bb += (b[i] - mb) * (b[i] - mb);
  }
  return ab / std::sqrt(aa * bb);
}

TEST(DwellClips, FlickeringLampsBandTheRowsAsLightsCsvSays) {
  const ScratchDir dir;
  ClipSetOptions o = plainOptions(1, 12);
  o.conditions->placement = SpotPlacement::kOff;
  // Not a whole number of flicker periods at 50 or 60 Hz mains (10 ms would hide 100 Hz).
  o.exposure_s = 0.012;
  ASSERT_TRUE(writeClipSet(o, dir.path() / "steady").frames.ok);
  o.flicker = 1.0;
  ASSERT_TRUE(writeClipSet(o, dir.path() / "flicker").frames.ok);
  for (const char* f : {"labels.csv", "clips.csv", "conditions.csv", "leds.csv"}) {
    EXPECT_EQ(readFile(dir.path() / "steady" / f), readFile(dir.path() / "flicker" / f)) << f;
  }
  const auto steady = rows(dir.path() / "steady" / "lights.csv");
  ASSERT_EQ(steady.size(), 1u);
  for (std::size_t i = 1; i < steady[0].size(); ++i) {
    EXPECT_EQ(std::stod(steady[0][i]), i == 6 || i == 7 ? 1.0 : 0.0) << "field " << i;
  }
  const auto light = rows(dir.path() / "flicker" / "lights.csv");
  ASSERT_EQ(light.size(), 1u);
  ASSERT_EQ(light[0].size(), 11u);
  const double mains = std::stod(light[0][1]), depth = std::stod(light[0][2]),
               readout = std::stod(light[0][3]), phase = std::stod(light[0][4]);
  EXPECT_TRUE(mains == 50.0 || mains == 60.0) << mains;
  EXPECT_GE(depth, 0.2);
  EXPECT_LE(depth, 1.0);
  EXPECT_GE(readout, 0.02);
  EXPECT_LE(readout, 0.033);
  EXPECT_EQ(std::stod(light[0][5]), 0.0);  // no change of light asked for
  // Each row is darker or brighter than in the steady set as the lamps' light over its
  // exposure says (the mean over 12 ms of 1 + depth cos(2 pi 2 mains t)).
  const int H = o.intrinsics.height;
  const double f = 2.0 * mains, E = 0.012;
  for (int j : {0, 1, 7}) {
    std::vector<double> expected(static_cast<std::size_t>(H)), seen(static_cast<std::size_t>(H));
    const std::vector<double> a = rowMeans(dir.path() / "flicker", j);
    const std::vector<double> b = rowMeans(dir.path() / "steady", j);
    double largest = 0.0;
    for (int y = 0; y < H; ++y) {
      const double t0 = j / 30.0 + phase + y * readout / H;
      const auto i = static_cast<std::size_t>(y);
      expected[i] = (std::sin(2.0 * M_PI * f * (t0 + E)) - std::sin(2.0 * M_PI * f * t0));
      seen[i] = a[i] - b[i];
      largest = std::max(largest, std::abs(seen[i]));
    }
    EXPECT_GT(correlation(expected, seen), 0.95) << "frame " << j;
    EXPECT_GT(largest, 5.0) << "frame " << j;  // levels, summed over the three channels
  }
}

TEST(DwellClips, TheRoomLightChangesAndAutoExposureFollows) {
  const ScratchDir dir;
  ClipSetOptions o = plainOptions(1, 120);
  o.seed = 19;  // key and ambient up by 1.59 at 1.09 s
  ASSERT_TRUE(writeClipSet(o, dir.path() / "steady").frames.ok);
  o.light_changes = 1.0;
  ASSERT_TRUE(writeClipSet(o, dir.path() / "changes").frames.ok);
  EXPECT_EQ(readFile(dir.path() / "steady" / "clips.csv"),
            readFile(dir.path() / "changes" / "clips.csv"));
  const auto light = rows(dir.path() / "changes" / "lights.csv");
  ASSERT_EQ(light.size(), 1u);
  ASSERT_EQ(light[0].size(), 11u);
  EXPECT_EQ(std::stod(light[0][1]), 0.0);  // no flicker asked for
  const double change_s = std::stod(light[0][5]), key = std::stod(light[0][6]),
               ambient = std::stod(light[0][7]);
  const int delay = std::stoi(light[0][8]), step = std::stoi(light[0][9]);
  const double rate = std::stod(light[0][10]);
  EXPECT_GE(change_s, 0.5);
  ASSERT_LE(change_s, 2.0) << "this seed changes the light late: the test wants time after it";
  EXPECT_TRUE((key >= 1.5 && key <= 2.5) || (key >= 0.4 && key <= 1.0 / 1.5)) << key;
  EXPECT_TRUE(ambient == 1.0 || ambient == key) << ambient;
  EXPECT_GE(delay, 1);
  EXPECT_LE(delay, 3);
  EXPECT_GE(step, 2);
  EXPECT_LE(step, 4);
  EXPECT_GE(rate, 0.3);
  EXPECT_LE(rate, 0.6);
  // conditions.csv: the lights change at change_s; the gain stays until `delay` frames later,
  // then moves in steps every `step` frames toward the gain of the old brightness.
  const auto before = rows(dir.path() / "steady" / "conditions.csv");
  const auto after = rows(dir.path() / "changes" / "conditions.csv");
  ASSERT_EQ(before.size(), 120u);
  ASSERT_EQ(after.size(), 120u);
  const double a0 = std::stod(before[0][2]), k0 = std::stod(before[0][3]),
               g0 = std::stod(before[0][4]);
  const double target = g0 * (a0 + k0) / (a0 * ambient + k0 * key);
  const int changed = static_cast<int>(std::ceil(change_s * 30.0 - 1e-9));
  double gain = g0;
  for (int j = 0; j < 120; ++j) {
    const auto& c = after[static_cast<std::size_t>(j)];
    const bool lit = j >= changed;
    EXPECT_NEAR(std::stod(c[2]), lit ? a0 * ambient : a0, 1e-6) << j;
    EXPECT_NEAR(std::stod(c[3]), lit ? k0 * key : k0, 1e-6) << j;
    const int since = j - changed - delay;
    if (lit && since >= 0 && since % step == 0) gain *= std::pow(target / gain, rate);
    EXPECT_NEAR(std::stod(c[4]), gain, 1e-5 * gain) << j;
  }
  EXPECT_LT(std::abs(std::log(gain / target)), 0.5 * std::abs(std::log(g0 / target)));
  // The image: the whole frame jumps with the light, then auto exposure brings it back.
  const auto mean = [&](const char* set, int j) {
    double m = 0.0;
    for (double r : rowMeans(dir.path() / set, j)) m += r;
    return m;
  };
  const double start = mean("changes", changed - 1);
  EXPECT_NEAR(start, mean("steady", changed - 1), 1e-9);
  const double jumped = mean("changes", changed);
  const double settled = mean("changes", 119);
  EXPECT_GT(std::abs(jumped - start), 0.1 * start);
  EXPECT_LT(std::abs(settled - start), 0.5 * std::abs(jumped - start));
  EXPECT_GT((jumped - start) * (key - 1.0), 0.0);  // brighter when the key light went up
}

TEST(DwellClips, ExposureTargetDarkensTheCameraOfTheSameClips) {
  const ScratchDir dir;
  ClipSetOptions o = plainOptions(4, 3);
  o.conditions.reset();  // the hard mix, where the target applies
  ASSERT_TRUE(writeClipSet(o, dir.path() / "full").frames.ok);
  o.exposure_target = 0.6;
  ASSERT_TRUE(writeClipSet(o, dir.path() / "dark").frames.ok);
  // The same users, targets and cameras...
  EXPECT_EQ(readFile(dir.path() / "full" / "clips.csv"),
            readFile(dir.path() / "dark" / "clips.csv"));
  // ... with every frame's gain as the rule gives (conditions.csv column 4).
  const auto full = rows(dir.path() / "full" / "conditions.csv");
  const auto dark = rows(dir.path() / "dark" / "conditions.csv");
  ASSERT_EQ(full.size(), 12u);
  ASSERT_EQ(dark.size(), 12u);
  int lower = 0;
  for (std::size_t j = 0; j < full.size(); ++j) {
    EXPECT_EQ(full[j][1], dark[j][1]) << j;  // surface
    const double ambient = std::stod(full[j][2]), key = std::stod(full[j][3]);
    const double gain = std::stod(full[j][4]);
    const double expected = std::min(gain, 0.6 / (0.85 * (ambient + key)));
    EXPECT_NEAR(std::stod(dark[j][4]), expected, 1e-5 * expected) << j;
    lower += expected < 0.99 * gain ? 1 : 0;
  }
  EXPECT_GE(lower, 3);  // at least one clip not in a dim room
  o.exposure_target = 0.1;
  EXPECT_EQ(errorOf<std::invalid_argument>([&] { writeClipSet(o, dir.path() / "bad"); }),
            "writeClipSet: exposure_target must be in [0.2, 1], got 0.1");
}

TEST(DwellClips, SharesMustBeSharesAndCountsNotNegative) {
  ClipSetOptions o = plainOptions(1, 2);
  o.changing_leds = 1.5;
  const ScratchDir dir;
  EXPECT_EQ(errorOf<std::invalid_argument>([&] { writeClipSet(o, dir.path()); }),
            "writeClipSet: changing_leds must be in [0, 1], got 1.5");
  o.changing_leds = 0.0;
  o.moving_objects = -1;
  EXPECT_EQ(errorOf<std::invalid_argument>([&] { writeClipSet(o, dir.path()); }),
            "writeClipSet: moving_objects must be >= 0, got -1");
  o.moving_objects = 0;
  o.flicker = -0.5;
  EXPECT_EQ(errorOf<std::invalid_argument>([&] { writeClipSet(o, dir.path()); }),
            "writeClipSet: flicker must be in [0, 1], got -0.5");
  o.flicker = 0.0;
  o.light_changes = 2.0;
  EXPECT_EQ(errorOf<std::invalid_argument>([&] { writeClipSet(o, dir.path()); }),
            "writeClipSet: light_changes must be in [0, 1], got 2");
}

TEST(DwellClips, SameSeedSameClipsOtherSeedOtherClips) {
  const ScratchDir dir;
  ClipSetOptions o = plainOptions(1, 8);
  o.conditions.reset();  // the hard mix
  ASSERT_TRUE(writeClipSet(o, dir.path() / "a").frames.ok);
  ASSERT_TRUE(writeClipSet(o, dir.path() / "b").frames.ok);
  o.seed = 12;
  ASSERT_TRUE(writeClipSet(o, dir.path() / "c").frames.ok);
  for (const char* f : {"labels.csv", "clips.csv", "conditions.csv", "000008.png"}) {
    EXPECT_EQ(readFile(dir.path() / "a" / f), readFile(dir.path() / "b" / f)) << f;
  }
  EXPECT_NE(readFile(dir.path() / "a" / "clips.csv"), readFile(dir.path() / "c" / "clips.csv"));
}

TEST(DwellClips, TremorMovesTheRestingSpotAndNothingElseDoes) {
  const ScratchDir dir;
  ClipSetOptions o = plainOptions(1, 40);
  o.tremor_amplitude = 0.0;
  ASSERT_TRUE(writeClipSet(o, dir.path() / "still").frames.ok);
  o.tremor_amplitude = 0.003;
  ASSERT_TRUE(writeClipSet(o, dir.path() / "tremor").frames.ok);
  const auto spread = [&](const fs::path& d) {
    const Clip c = readClipRows(d, o.intrinsics).at(0);
    const std::vector<LabelRow> labels = readLabelRows(d);
    double lo_x = 1e9, hi_x = -1e9, lo_y = 1e9, hi_y = -1e9;
    int n = 0;
    for (int j = 0; j < c.frames; ++j) {
      const LabelRow& l = labels.at(static_cast<std::size_t>(j));
      if (j / c.fps < c.arrive_s || !l.visible) continue;
      lo_x = std::min(lo_x, l.px.x());
      hi_x = std::max(hi_x, l.px.x());
      lo_y = std::min(lo_y, l.px.y());
      hi_y = std::max(hi_y, l.px.y());
      ++n;
    }
    EXPECT_GE(n, 10);
    return std::max(hi_x - lo_x, hi_y - lo_y);
  };
  EXPECT_EQ(spread(dir.path() / "still"), 0.0);
  const double trembling = spread(dir.path() / "tremor");
  EXPECT_GT(trembling, 0.05);
  EXPECT_LT(trembling, 3.0);
}

TEST(DwellClips, BadOptionsNameTheOption) {
  const ScratchDir dir;
  ClipSetOptions o = plainOptions(1, 10);
  o.frames_per_clip = 1;
  EXPECT_NE(errorOf([&] { writeClipSet(o, dir.path()); }).find("frames_per_clip"),
            std::string::npos);
  o = plainOptions(1, 10);
  o.fps = 0.0;
  EXPECT_NE(errorOf([&] { writeClipSet(o, dir.path()); }).find("fps"), std::string::npos);
  o = plainOptions(1, 10);
  o.no_spot_fraction = 1.5;
  EXPECT_NE(errorOf([&] { writeClipSet(o, dir.path()); }).find("no_spot_fraction"),
            std::string::npos);
  o = plainOptions(1, 10);
  o.start_distance_max_m = 0.01;
  EXPECT_NE(errorOf([&] { writeClipSet(o, dir.path()); }).find("start_distance_max_m"),
            std::string::npos);
  o = plainOptions(-1, 10);
  EXPECT_NE(errorOf([&] { writeClipSet(o, dir.path()); }).find("clips"), std::string::npos);
}

TEST(DwellClips, AFolderThatCannotBeMadeIsAnErrorNamingIt) {
  const ScratchDir dir;
  std::ofstream(dir.path() / "file") << "x";
  const ClipSetResult r = writeClipSet(plainOptions(1, 4), dir.path() / "file" / "clips");
  EXPECT_FALSE(r.frames.ok);
  EXPECT_NE(r.frames.error.find((dir.path() / "file").string()), std::string::npos)
      << r.frames.error;
}

}  // namespace
}  // namespace laserbt::drivers::sim::world
