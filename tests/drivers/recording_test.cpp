// Recorder and Recording: byte-exact round trip, robot state, and clear errors for broken files.
#include "drivers/recording.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <random>
#include <utility>

#include "tests/drivers/drivers_test_support.h"
#include "tests/error_message.h"

namespace laserbt::drivers {
namespace {

namespace fs = std::filesystem;

RgbdFrame randomFrame(std::mt19937& rng, int w, int h, std::uint64_t sequence) {
  RgbdFrame f;
  std::uniform_int_distribution<int> byte(0, 255);
  std::uniform_int_distribution<int> depth(0, 65535);
  std::uniform_real_distribution<double> focal(300.0, 900.0);
  f.color = {w, h, std::vector<std::uint8_t>(static_cast<std::size_t>(w) * h * 3)};
  for (auto& b : f.color.bgr) b = static_cast<std::uint8_t>(byte(rng));
  f.depth = {w, h, std::vector<std::uint16_t>(static_cast<std::size_t>(w) * h)};
  for (auto& d : f.depth.mm) d = static_cast<std::uint16_t>(depth(rng));
  f.intrinsics = {w, h, focal(rng), focal(rng), w / 2.0 + 0.1234567891234, h / 2.0 - 1e-9};
  f.stamp =
      Timestamp{1'700'000'000'123'456'789LL + static_cast<std::int64_t>(sequence) * 33'333'333};
  f.sequence = sequence;
  return f;
}

void writeText(const fs::path& file, const std::string& text) {
  std::ofstream out(file, std::ios::trunc | std::ios::binary);
  out << text;
}

// The message of the std::runtime_error that `call` throws ("" when it throws nothing).
template <class F>
std::string errorOf(F&& call) {
  return test_support::errorOf<std::runtime_error>(std::forward<F>(call));
}

class RecordingTest : public ::testing::Test {
 protected:
  // A recording of three random 32x24 frames.
  fs::path recordThree() {
    const fs::path rec = dir_.path() / "rec";
    Recorder r(rec);
    std::mt19937 rng(7);
    for (std::uint64_t i = 0; i < 3; ++i) {
      frames_.push_back(randomFrame(rng, 32, 24, 10 + i));
      EXPECT_TRUE(r.writeFrame(frames_.back()).ok());
    }
    return rec;
  }

  testing::ScratchDir dir_;
  std::vector<RgbdFrame> frames_;
};

TEST_F(RecordingTest, RoundTripIsExact) {
  const fs::path rec = dir_.path() / "rec";
  std::mt19937 rng(42);
  std::vector<RgbdFrame> written;
  {
    Recorder r(rec);
    for (std::uint64_t i = 0; i < 4; ++i) {
      written.push_back(randomFrame(rng, 40 + static_cast<int>(i), 30, i * 2));
      const RecordResult res = r.writeFrame(written.back());
      ASSERT_TRUE(res.ok()) << res.message;
    }
    RgbdFrame color_only = randomFrame(rng, 16, 8, 100);
    color_only.depth = DepthImage{};
    written.push_back(color_only);
    ASSERT_TRUE(r.writeFrame(color_only).ok());
    EXPECT_EQ(r.frameCount(), 5u);
  }
  const Recording recording = Recording::open(rec);
  ASSERT_EQ(recording.frameCount(), written.size());
  EXPECT_NO_THROW(recording.verify());
  RgbdFrame back;
  for (std::size_t i = 0; i < written.size(); ++i) {
    const RecordResult res = recording.loadFrame(i, back);
    ASSERT_TRUE(res.ok()) << res.message;
    const RgbdFrame& w = written[i];
    EXPECT_EQ(back.color.width, w.color.width);
    EXPECT_EQ(back.color.height, w.color.height);
    EXPECT_EQ(back.color.bgr, w.color.bgr) << i;
    EXPECT_EQ(back.depth.width, w.depth.width);
    EXPECT_EQ(back.depth.height, w.depth.height);
    EXPECT_EQ(back.depth.mm, w.depth.mm) << i;
    EXPECT_EQ(back.stamp, w.stamp);
    EXPECT_EQ(back.sequence, w.sequence);
    EXPECT_EQ(back.intrinsics.width, w.intrinsics.width);
    EXPECT_EQ(back.intrinsics.height, w.intrinsics.height);
    // Doubles survive the text format bit for bit.
    EXPECT_EQ(back.intrinsics.fx, w.intrinsics.fx);
    EXPECT_EQ(back.intrinsics.fy, w.intrinsics.fy);
    EXPECT_EQ(back.intrinsics.cx, w.intrinsics.cx);
    EXPECT_EQ(back.intrinsics.cy, w.intrinsics.cy);
    EXPECT_EQ(recording.frame(i).index, i);
  }
  EXPECT_TRUE(recording.frame(4).depth_file.empty());
  EXPECT_EQ(recording.frame(0).color_file, rec / "frames" / "000000.color.png");
}

TEST_F(RecordingTest, RobotStateRoundTripIsExact) {
  const fs::path rec = dir_.path() / "rec";
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  std::vector<JointState> joints;
  std::vector<GripperState> grippers;
  {
    Recorder r(rec);
    for (int i = 0; i < 20; ++i) {
      JointState j{Timestamp{i * 10'000'001LL},
                   {"joint_1", "joint_2"},
                   {u(rng), u(rng)},
                   {u(rng), u(rng)},
                   {u(rng), std::numeric_limits<double>::quiet_NaN()}};
      joints.push_back(j);
      ASSERT_TRUE(r.writeJointState(j).ok());
      GripperState g{Timestamp{i * 7LL}, u(rng) * 0.01, 0.25, i % 2 == 0};
      grippers.push_back(g);
      ASSERT_TRUE(r.writeGripperState(g).ok());
    }
  }
  const Recording recording = Recording::open(rec);
  EXPECT_EQ(recording.frameCount(), 0u);
  const auto j = recording.readJointStates();
  const auto g = recording.readGripperStates();
  ASSERT_EQ(j.size(), joints.size());
  ASSERT_EQ(g.size(), grippers.size());
  for (std::size_t i = 0; i < j.size(); ++i) {
    EXPECT_EQ(j[i].stamp, joints[i].stamp);
    EXPECT_EQ(j[i].names, joints[i].names);
    EXPECT_EQ(j[i].position, joints[i].position);
    EXPECT_EQ(j[i].velocity, joints[i].velocity);
    EXPECT_EQ(j[i].effort[0], joints[i].effort[0]);
    EXPECT_TRUE(std::isnan(j[i].effort[1]));  // non-finite values come back as NaN
    EXPECT_EQ(g[i].stamp, grippers[i].stamp);
    EXPECT_EQ(g[i].position, grippers[i].position);
    EXPECT_EQ(g[i].effort, grippers[i].effort);
    EXPECT_EQ(g[i].holding, grippers[i].holding);
  }
}

TEST_F(RecordingTest, InvalidFramesAreRejectedWithoutWriting) {
  Recorder r(dir_.path() / "rec");
  RgbdFrame f;
  RecordResult res = r.writeFrame(f);
  EXPECT_EQ(res.status, RecordStatus::kInvalidData);
  EXPECT_EQ(res.message, "frame has no image");
  f.color = {4, 4, std::vector<std::uint8_t>(47)};
  res = r.writeFrame(f);
  EXPECT_EQ(res.status, RecordStatus::kInvalidData);
  EXPECT_EQ(res.message, "colour image 4x4 has 47 bytes");
  f.color.bgr.resize(48);
  f.depth = {4, 3, std::vector<std::uint16_t>(16)};
  res = r.writeFrame(f);
  EXPECT_EQ(res.message, "depth image 4x3 has 16 pixels");
  EXPECT_EQ(r.frameCount(), 0u);
  EXPECT_TRUE(fs::is_empty(dir_.path() / "rec" / "frames"));
}

TEST_F(RecordingTest, RefusesToOverwriteARecording) {
  const fs::path rec = recordThree();
  EXPECT_EQ(errorOf([&] { Recorder again(rec); }),
            "'" + rec.string() + "' already holds a recording");
  EXPECT_THROW(Recorder(dir_.path() / "x", RecorderParams{10}), std::invalid_argument);
}

TEST_F(RecordingTest, MissingOrWrongManifestIsNamed) {
  const fs::path rec = recordThree();
  const fs::path manifest = rec / "recording.json";
  writeText(manifest, "{\"format\": \"laserbt-recording\", \"version\": 2}");
  EXPECT_EQ(errorOf([&] { Recording::open(rec); }),
            "'" + manifest.string() + "' has format version 2, this laserbt reads 1");
  writeText(manifest, "{\"format\": \"something else\"}");
  EXPECT_EQ(errorOf([&] { Recording::open(rec); }),
            "'" + manifest.string() + "' is not a laserbt recording");
  writeText(manifest, "{\"format\": ");
  EXPECT_EQ(errorOf([&] {
              Recording::open(rec);
            }).rfind("'" + manifest.string() + "' is not valid JSON: ", 0),
            0u);
  fs::remove(manifest);
  EXPECT_EQ(errorOf([&] { Recording::open(rec); }), "cannot open '" + manifest.string() + "'");
}

TEST_F(RecordingTest, CorruptMetadataIsNamed) {
  const fs::path rec = recordThree();
  const fs::path meta = rec / "frames" / "000001.json";
  writeText(meta, "{\"index\": 1, \"stamp_ns\": \"soon\"}");
  const std::string msg = errorOf([&] { Recording::open(rec); });
  EXPECT_EQ(msg.rfind("'" + meta.string() + "' is not valid frame metadata: ", 0), 0u) << msg;
  writeText(meta, "not json");
  EXPECT_EQ(
      errorOf([&] { Recording::open(rec); }).rfind("'" + meta.string() + "' is not valid JSON", 0),
      0u);
}

TEST_F(RecordingTest, MissingFramesAndImagesAreNamed) {
  const fs::path rec = recordThree();
  fs::remove(rec / "frames" / "000002.depth.png");
  EXPECT_EQ(errorOf([&] { Recording::open(rec); }),
            "'" + (rec / "frames" / "000002.depth.png").string() + "' is missing (named by '" +
                (rec / "frames" / "000002.json").string() + "')");
  fs::remove(rec / "frames" / "000001.json");
  EXPECT_EQ(errorOf([&] { Recording::open(rec); }),
            "'" + (rec / "frames" / "000001.json").string() + "' is missing (found '000002.json')");
}

TEST_F(RecordingTest, CorruptImageIsReportedOnLoad) {
  const fs::path rec = recordThree();
  const fs::path png = rec / "frames" / "000001.color.png";
  writeText(png, "\x89PNG garbage");
  const Recording recording = Recording::open(rec);  // existence is all open() checks
  RgbdFrame f;
  EXPECT_TRUE(recording.loadFrame(0, f).ok());
  const RecordResult res = recording.loadFrame(1, f);
  EXPECT_EQ(res.status, RecordStatus::kCorrupt);
  EXPECT_EQ(res.message, "cannot decode '" + png.string() + "'");
  EXPECT_EQ(errorOf([&] { recording.verify(); }), res.message);
}

TEST_F(RecordingTest, ImageDisagreeingWithMetadataIsReported) {
  const fs::path rec = recordThree();
  // Swap in frame 0's depth image as frame 1's colour image: decodes, but is 16-bit grey.
  fs::copy_file(rec / "frames" / "000000.depth.png", rec / "frames" / "000001.color.png",
                fs::copy_options::overwrite_existing);
  const Recording recording = Recording::open(rec);
  RgbdFrame f;
  const RecordResult res = recording.loadFrame(1, f);
  EXPECT_EQ(res.status, RecordStatus::kCorrupt);
  EXPECT_NE(res.message.find("000001.color.png"), std::string::npos) << res.message;
  EXPECT_NE(res.message.find("metadata says 32x24"), std::string::npos) << res.message;
}

TEST_F(RecordingTest, CorruptStateLineNamesFileAndLine) {
  const fs::path rec = dir_.path() / "rec";
  {
    Recorder r(rec);
    ASSERT_TRUE(r.writeJointState({Timestamp{1}, {"a"}, {0.0}, {0.0}, {0.0}}).ok());
    ASSERT_TRUE(r.writeGripperState({Timestamp{1}, 0.01, 0.0, false}).ok());
  }
  {
    std::ofstream out(rec / "joint_states.jsonl", std::ios::app);
    out << "\n{\"stamp_ns\": 2, \"names\": [\"a\"]}\n";
  }
  const Recording recording = Recording::open(rec);
  const std::string msg = errorOf([&] { recording.readJointStates(); });
  EXPECT_EQ(msg.rfind((rec / "joint_states.jsonl").string() + ":3: ", 0), 0u) << msg;
  EXPECT_NE(msg.find("'position' not found"), std::string::npos) << msg;
  fs::remove(rec / "gripper_states.jsonl");
  EXPECT_EQ(errorOf([&] { recording.readGripperStates(); }),
            "cannot open '" + (rec / "gripper_states.jsonl").string() + "'");
}

}  // namespace
}  // namespace laserbt::drivers
