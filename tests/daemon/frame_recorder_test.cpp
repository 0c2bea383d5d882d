// The daemon's recording of its camera frames: what is offered is written bit for bit in the
// recording format, the camera thread never waits (frames offered while the slot is full are
// dropped and counted), and a failed write ends the recording without an exception.

#include "apps/daemon/frame_recorder.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <thread>

#include "daemon_test_support.h"
#include "drivers/recording.h"

namespace laserbt::daemon {
namespace {

using namespace std::chrono_literals;

// Frame n of a small (or, with `full`, a 640 x 480) camera.
drivers::RgbdFrame frameNumber(std::uint64_t n, bool full = false) {
  const int w = full ? 640 : 64, h = full ? 480 : 48;
  drivers::RgbdFrame f;
  f.color.width = w;
  f.color.height = h;
  f.color.bgr.resize(static_cast<std::size_t>(w) * h * 3);
  for (std::size_t i = 0; i < f.color.bgr.size(); ++i) {
    f.color.bgr[i] = static_cast<std::uint8_t>((i * 7 + n * 13) & 0xFF);
  }
  f.depth.width = w;
  f.depth.height = h;
  f.depth.mm.resize(static_cast<std::size_t>(w) * h);
  for (std::size_t i = 0; i < f.depth.mm.size(); ++i) {
    f.depth.mm[i] = static_cast<std::uint16_t>(i % 5 == 0 ? 0 : 400 + i + n);
  }
  f.intrinsics.width = w;
  f.intrinsics.height = h;
  f.intrinsics.fx = f.intrinsics.fy = 60.0;
  f.intrinsics.cx = 32.0;
  f.intrinsics.cy = 24.0;
  f.stamp = Timestamp{std::chrono::milliseconds(1000 + 33 * static_cast<std::int64_t>(n))};
  f.sequence = n + 1;
  return f;
}

TEST(FrameRecorderTest, WritesWhatItIsOfferedBitForBit) {
  const auto dir = test::testDir() / "rec";
  {
    FrameRecorder recorder(dir, {});
    EXPECT_EQ(recorder.directory(), dir);
    for (std::uint64_t n = 0; n < 5; ++n) {
      recorder.offer(frameNumber(n));
      recorder.flush();  // one at a time: none dropped
    }
    const FrameRecorderStats s = recorder.stats();
    EXPECT_EQ(s.written, 5u);
    EXPECT_EQ(s.dropped, 0u);
    EXPECT_FALSE(s.failed);
    EXPECT_TRUE(s.error.empty());
  }
  const drivers::Recording r = drivers::Recording::open(dir);
  ASSERT_EQ(r.frameCount(), 5u);
  drivers::RgbdFrame got;
  for (std::uint64_t n = 0; n < 5; ++n) {
    SCOPED_TRACE(n);
    ASSERT_TRUE(r.loadFrame(n, got).ok());
    const drivers::RgbdFrame want = frameNumber(n);
    EXPECT_EQ(got.color.bgr, want.color.bgr);
    EXPECT_EQ(got.depth.mm, want.depth.mm);
    EXPECT_EQ(got.stamp, want.stamp);
    EXPECT_EQ(got.sequence, want.sequence);
    EXPECT_EQ(r.frame(n).intrinsics.fx, 60.0);
  }
}

TEST(FrameRecorderTest, FramesOfferedWhileTheSlotIsFullAreDroppedAndCounted) {
  const auto dir = test::testDir() / "rec";
  std::size_t offered = 0;
  FrameRecorderStats s;
  {
    // A write of a full frame takes tens of milliseconds and an offer a fraction of one: frames
    // offered back to back soon find the slot full (at most 5 s of them).
    FrameRecorder recorder(dir, {});
    drivers::RgbdFrame frame = frameNumber(0, true);
    const auto deadline = std::chrono::steady_clock::now() + 5s;
    for (std::uint64_t n = 0; n < 40 || (recorder.stats().dropped == 0 &&
                                          std::chrono::steady_clock::now() < deadline);
         ++n, ++offered) {
      frame.sequence = n + 1;
      frame.stamp = Timestamp{std::chrono::milliseconds(1000 + 33 * static_cast<std::int64_t>(n))};
      recorder.offer(frame);
    }
    recorder.flush();
    s = recorder.stats();
  }
  EXPECT_GE(s.written, 1u);
  EXPECT_GE(s.dropped, 1u);
  EXPECT_EQ(s.written + s.dropped, offered);
  // What was written is a recording of whole frames, in the order they came.
  const drivers::Recording r = drivers::Recording::open(dir);
  ASSERT_EQ(r.frameCount(), s.written);
  for (std::size_t i = 1; i < r.frameCount(); ++i) {
    EXPECT_GT(r.frame(i).sequence, r.frame(i - 1).sequence);
  }
  r.verify();
}

TEST(FrameRecorderTest, AFailedWriteEndsTheRecordingNotTheCaller) {
  const auto dir = test::testDir() / "rec";
  FrameRecorder recorder(dir, {});
  recorder.offer(frameNumber(0));
  recorder.flush();
  drivers::RgbdFrame broken = frameNumber(1);
  broken.color.bgr.resize(10);  // not width x height x 3
  recorder.offer(broken);
  recorder.flush();
  FrameRecorderStats s = recorder.stats();
  EXPECT_TRUE(s.failed);
  EXPECT_FALSE(s.error.empty());
  EXPECT_EQ(s.written, 1u);
  // Later frames are ignored, not queued, and nothing throws.
  recorder.offer(frameNumber(2));
  recorder.flush();
  s = recorder.stats();
  EXPECT_EQ(s.written, 1u);
  EXPECT_EQ(s.dropped, 0u);
}

TEST(FrameRecorderTest, ItEndsAtItsLimit) {
  const auto dir = test::testDir() / "rec";
  {
    FrameRecorder recorder(dir, {}, 3);
    for (std::uint64_t n = 0; n < 6; ++n) {
      recorder.offer(frameNumber(n));
      recorder.flush();
    }
    const FrameRecorderStats s = recorder.stats();
    EXPECT_EQ(s.written, 3u);
    EXPECT_EQ(s.dropped, 0u);  // frames past the limit are not "dropped"
    EXPECT_TRUE(s.limit_reached);
    EXPECT_FALSE(s.failed);
  }
  const drivers::Recording r = drivers::Recording::open(dir);
  ASSERT_EQ(r.frameCount(), 3u);
  EXPECT_EQ(r.frame(2).sequence, 3u);  // the first three
}

TEST(FrameRecorderTest, AFolderThatHoldsARecordingIsRefused) {
  const auto dir = test::testDir() / "rec";
  { FrameRecorder first(dir, {}); }
  try {
    FrameRecorder second(dir, {});
    FAIL() << "a second recording into the same folder was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(dir.string()), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace laserbt::daemon
