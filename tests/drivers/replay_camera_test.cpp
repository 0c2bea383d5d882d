// ReplayCamera: recorded pace on a ManualClock, as fast as possible, end of recording, errors.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <fstream>
#include <thread>

#include "drivers/recording.h"
#include "tests/drivers/drivers_test_support.h"

namespace laserbt::drivers {
namespace {

namespace fs = std::filesystem;
using std::chrono::milliseconds;

// Five 8x6 frames recorded at 100, 133, 166, 199, 300 ms (sequence 7..11), grey level = index.
fs::path recordFive(const fs::path& dir) {
  const fs::path rec = dir / "rec";
  Recorder r(rec);
  const int stamps_ms[] = {100, 133, 166, 199, 300};
  for (int i = 0; i < 5; ++i) {
    RgbdFrame f;
    f.color = {8, 6, std::vector<std::uint8_t>(8 * 6 * 3, static_cast<std::uint8_t>(i))};
    f.depth = {8, 6, std::vector<std::uint16_t>(8 * 6, static_cast<std::uint16_t>(1000 + i))};
    f.intrinsics = {8, 6, 10.0, 11.0, 4.0, 3.0};
    f.stamp = milliseconds(stamps_ms[i]);
    f.sequence = 7 + i;
    EXPECT_TRUE(r.writeFrame(f).ok());
  }
  return rec;
}

TEST(ReplayCamera, RecordedPaceOnManualClock) {
  testing::ScratchDir dir;
  ManualClock clock(Timestamp{std::chrono::seconds(50)});
  ReplayCamera cam(recordFive(dir.path()), clock);
  EXPECT_EQ(cam.info().intrinsics.fx, 10.0);
  EXPECT_TRUE(cam.info().has_depth);
  EXPECT_DOUBLE_EQ(cam.info().frame_rate_hz, 4.0 / 0.2);

  auto f = cam.grab(Duration{0});
  ASSERT_TRUE(f.has_value());
  EXPECT_EQ(f->sequence, 7u);
  EXPECT_EQ(f->stamp, std::chrono::seconds(50));  // shifted onto the replay clock
  EXPECT_EQ(f->color.bgr[0], 0);
  EXPECT_FALSE(cam.grab(milliseconds(10)).has_value());  // nothing new yet, and no re-stamp

  clock.advance(milliseconds(32));
  EXPECT_FALSE(cam.grab(Duration{0}).has_value());
  clock.advance(milliseconds(1));
  f = cam.grab(Duration{0});
  ASSERT_TRUE(f.has_value());
  EXPECT_EQ(f->sequence, 8u);
  EXPECT_EQ(f->stamp, std::chrono::seconds(50) + milliseconds(33));

  clock.advance(milliseconds(100));  // 133 ms: frames 2 and 3 are due; only the newest comes
  f = cam.grab(Duration{0});
  ASSERT_TRUE(f.has_value());
  EXPECT_EQ(f->sequence, 10u);
  EXPECT_EQ(f->depth.mm[0], 1003);
  EXPECT_EQ(f->stamp, std::chrono::seconds(50) + milliseconds(99));
  EXPECT_FALSE(cam.finished());

  clock.advance(milliseconds(67));
  f = cam.grab(Duration{0});
  ASSERT_TRUE(f.has_value());
  EXPECT_EQ(f->sequence, 11u);
  EXPECT_TRUE(cam.finished());
  clock.advance(std::chrono::seconds(10));
  EXPECT_FALSE(cam.grab(Duration{0}).has_value());  // a finished replay is a frozen camera
  EXPECT_TRUE(cam.lastError().empty());
}

TEST(ReplayCamera, AsFastAsPossibleKeepsRecordedStamps) {
  testing::ScratchDir dir;
  ManualClock clock;
  ReplayCamera cam(recordFive(dir.path()), clock, {ReplayPace::kAsFastAsPossible});
  const int stamps_ms[] = {100, 133, 166, 199, 300};
  for (int i = 0; i < 5; ++i) {
    const auto f = cam.grab(Duration{0});
    ASSERT_TRUE(f.has_value()) << i;
    EXPECT_EQ(f->sequence, 7u + i);
    EXPECT_EQ(f->stamp, milliseconds(stamps_ms[i]));
    EXPECT_EQ(f->color.bgr[5], i);
  }
  EXPECT_TRUE(cam.finished());
  EXPECT_FALSE(cam.grab(Duration{0}).has_value());
}

TEST(ReplayCamera, WaitModeWaitsForClockAdvancedElsewhere) {
  testing::ScratchDir dir;
  ManualClock clock;
  ReplayParams params;
  params.wait = true;
  params.poll_period = std::chrono::microseconds(100);
  ReplayCamera cam(recordFive(dir.path()), clock, params);
  ASSERT_TRUE(cam.grab(Duration{0}).has_value());
  // Times out on the clock: it waits until 10 ms of simulated time have passed, no longer.
  std::atomic<bool> done{false};
  std::thread sim([&] {
    while (!done.load()) {
      clock.advance(milliseconds(1));
      std::this_thread::sleep_for(std::chrono::microseconds(50));
    }
  });
  const auto f = cam.grab(milliseconds(200));
  const Timestamp got_at = clock.now();
  done = true;
  sim.join();
  ASSERT_TRUE(f.has_value());
  EXPECT_EQ(f->sequence, 8u);
  EXPECT_GE(got_at, milliseconds(33));
}

TEST(ReplayCamera, WaitModeGivesUpAtTimeout) {
  testing::ScratchDir dir;
  ManualClock clock;
  ReplayParams params;
  params.wait = true;
  params.poll_period = std::chrono::microseconds(100);
  ReplayCamera cam(recordFive(dir.path()), clock, params);
  ASSERT_TRUE(cam.grab(Duration{0}).has_value());
  std::atomic<bool> done{false};
  std::thread sim([&] {
    while (!done.load()) {
      clock.advance(milliseconds(1));
      std::this_thread::sleep_for(std::chrono::microseconds(50));
    }
  });
  const Timestamp asked_at = clock.now();
  const auto f = cam.grab(milliseconds(5));
  const Timestamp returned_at = clock.now();
  done = true;
  sim.join();
  if (returned_at - asked_at < milliseconds(33)) {
    EXPECT_FALSE(f.has_value());  // gave up before frame 1 was due
  }
  EXPECT_GE(returned_at - asked_at, milliseconds(5));
}

TEST(ReplayCamera, CorruptImageSkipsFrameWithNamedError) {
  testing::ScratchDir dir;
  const fs::path rec = recordFive(dir.path());
  const fs::path bad = rec / "frames" / "000001.depth.png";
  std::ofstream(bad, std::ios::trunc) << "broken";
  ManualClock clock;
  ReplayCamera cam(rec, clock, {ReplayPace::kAsFastAsPossible});
  ASSERT_TRUE(cam.grab(Duration{0}).has_value());
  EXPECT_FALSE(cam.grab(Duration{0}).has_value());
  EXPECT_EQ(cam.lastError(), "cannot decode '" + bad.string() + "'");
  const auto f = cam.grab(Duration{0});
  ASSERT_TRUE(f.has_value());
  EXPECT_EQ(f->sequence, 9u);
  EXPECT_TRUE(cam.lastError().empty());
}

TEST(ReplayCamera, SetupErrorsThrow) {
  testing::ScratchDir dir;
  ManualClock clock;
  { Recorder empty(dir.path() / "empty"); }
  try {
    ReplayCamera cam(dir.path() / "empty", clock);
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()),
              "recording '" + (dir.path() / "empty").string() + "' holds no frames");
  }
  EXPECT_THROW(ReplayCamera(dir.path() / "nowhere", clock), std::runtime_error);
  ReplayParams bad;
  bad.poll_period = Duration{0};
  EXPECT_THROW(ReplayCamera(recordFive(dir.path()), clock, bad), std::invalid_argument);
}

}  // namespace
}  // namespace laserbt::drivers
