// The example plugin's test-pattern camera through the Camera interface, on a ManualClock.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <stdexcept>

#include "drivers/plugins/example/example_camera.h"
#include "tests/drivers/drivers_test_support.h"

namespace laserbt::drivers {
namespace {

using std::chrono::milliseconds;

TEST(ExampleCamera, InfoFollowsParameters) {
  ManualClock clock;
  const auto cam = testing::examplePlugin().createCamera(
      {{"width", "320"}, {"height", "240"}, {"rate_hz", "15"}}, clock);
  const CameraInfo info = cam->info();
  EXPECT_EQ(info.name, "example:pattern");
  EXPECT_EQ(info.intrinsics.width, 320);
  EXPECT_EQ(info.intrinsics.height, 240);
  EXPECT_DOUBLE_EQ(info.intrinsics.fx, 307.5);
  EXPECT_DOUBLE_EQ(info.intrinsics.cy, 120.0);
  EXPECT_DOUBLE_EQ(info.frame_rate_hz, 15.0);
  EXPECT_TRUE(info.has_depth);
}

TEST(ExampleCamera, DeliversNewestFrameOnceWithAcquisitionStamp) {
  ManualClock clock(Timestamp{std::chrono::seconds(5)});
  const auto cam = testing::examplePlugin().createCamera(
      {{"width", "64"}, {"height", "48"}, {"rate_hz", "10"}, {"depth_mm", "800"}}, clock);
  auto f = cam->grab(milliseconds(50));
  ASSERT_TRUE(f.has_value());
  EXPECT_EQ(f->sequence, 0u);
  EXPECT_EQ(f->stamp, std::chrono::seconds(5));
  EXPECT_EQ(f->color.width, 64);
  EXPECT_EQ(f->color.bgr.size(), 64u * 48u * 3u);
  EXPECT_EQ(f->depth.mm.size(), 64u * 48u);
  EXPECT_EQ(f->depth.mm[0], 800);
  EXPECT_EQ(f->depth.mm[47 * 64], 847);  // one millimetre per row
  EXPECT_EQ(f->intrinsics.width, 64);
  // No new frame: nothing, not the old frame with a new stamp.
  clock.advance(milliseconds(99));
  EXPECT_FALSE(cam->grab(milliseconds(50)).has_value());
  // Frames 1..3 arrived; only the newest is handed out, stamped when it was acquired.
  clock.advance(milliseconds(250));
  f = cam->grab(milliseconds(50));
  ASSERT_TRUE(f.has_value());
  EXPECT_EQ(f->sequence, 3u);
  EXPECT_EQ(f->stamp, std::chrono::seconds(5) + milliseconds(300));
  EXPECT_FALSE(cam->grab(Duration{0}).has_value());
}

TEST(ExampleCamera, PatternChangesFromFrameToFrame) {
  ManualClock clock;
  const auto cam = testing::examplePlugin().createCamera(
      {{"width", "64"}, {"height", "48"}, {"rate_hz", "10"}}, clock);
  const auto a = cam->grab(Duration{0});
  clock.advance(milliseconds(100));
  const auto b = cam->grab(Duration{0});
  ASSERT_TRUE(a && b);
  EXPECT_NE(a->color.bgr, b->color.bgr);
  EXPECT_EQ(a->depth.mm, b->depth.mm);
  // The same sequence number always draws the same pattern.
  example::ExampleCameraParams p;
  p.width = 64;
  p.height = 48;
  RgbdFrame again;
  example::drawTestPattern(p, 1, again);
  EXPECT_EQ(again.color.bgr, b->color.bgr);
}

TEST(ExampleCamera, FrozenCameraStopsDelivering) {
  ManualClock clock;
  const auto cam = testing::examplePlugin().createCamera(
      {{"width", "8"}, {"height", "8"}, {"rate_hz", "100"}, {"freeze_after", "2"}}, clock);
  ASSERT_TRUE(cam->grab(Duration{0}).has_value());
  clock.advance(milliseconds(10));
  const auto f = cam->grab(Duration{0});
  ASSERT_TRUE(f.has_value());
  EXPECT_EQ(f->sequence, 1u);
  for (int i = 0; i < 5; ++i) {
    clock.advance(milliseconds(10));
    EXPECT_FALSE(cam->grab(Duration{0}).has_value()) << i;
  }
}

TEST(ExampleCamera, MaxLevelTopsTheGradientNotTheSquare) {
  example::ExampleCameraParams p;
  p.width = 64;
  p.height = 48;
  RgbdFrame frame;
  example::drawTestPattern(p, 100, frame);  // 200 by default
  const auto above200 = [&] {  // bytes above 200 outside the square (and the first pixel)
    int n = 0;
    for (std::size_t i = 3; i < frame.color.bgr.size(); ++i) {
      n += frame.color.bgr[i] > 200 && frame.color.bgr[i] != 255 ? 1 : 0;
    }
    return n;
  };
  EXPECT_EQ(above200(), 0);
  const int square = 6 * 6 * 3;  // side min(64, 48) / 8, all three channels
  EXPECT_EQ(std::count(frame.color.bgr.begin() + 3, frame.color.bgr.end(), 255), square);
  p.max_level = 255;
  example::drawTestPattern(p, 100, frame);
  EXPECT_GT(above200(), 100);
  EXPECT_EQ(std::count(frame.color.bgr.begin() + 3, frame.color.bgr.end(), 255), square);
  ManualClock clock;
  p.max_level = 0;
  EXPECT_THROW(example::ExampleCamera(p, clock), std::invalid_argument);
  p.max_level = 256;
  EXPECT_THROW(example::ExampleCamera(p, clock), std::invalid_argument);
}

TEST(ExampleCamera, EveryFrameIsADifferentPictureEvenWhereTheSquareCannotMove) {
  // At width 4 the square has nowhere to go; the frame number in the first pixel still differs.
  example::ExampleCameraParams p;
  p.width = 4;
  p.height = 4;
  RgbdFrame a;
  RgbdFrame b;
  example::drawTestPattern(p, 7, a);
  example::drawTestPattern(p, 8, b);
  EXPECT_NE(a.color.bgr, b.color.bgr);
  EXPECT_EQ(a.color.bgr[0], 7);
  EXPECT_EQ(b.color.bgr[0], 8);
  EXPECT_TRUE(std::equal(a.color.bgr.begin() + 3, a.color.bgr.end(), b.color.bgr.begin() + 3));
}

TEST(ExampleCamera, RepeatAfterResendsOnePictureUnderNewNumbersAndStamps) {
  ManualClock clock;
  const auto cam = testing::examplePlugin().createCamera(
      {{"width", "16"}, {"height", "8"}, {"rate_hz", "100"}, {"repeat_after", "2"}}, clock);
  const auto f0 = cam->grab(Duration{0});
  clock.advance(milliseconds(10));
  const auto f1 = cam->grab(Duration{0});
  ASSERT_TRUE(f0 && f1);
  EXPECT_NE(f0->color.bgr, f1->color.bgr);
  for (std::uint64_t n = 2; n < 6; ++n) {
    clock.advance(milliseconds(10));
    const auto f = cam->grab(Duration{0});
    ASSERT_TRUE(f.has_value()) << n;
    EXPECT_EQ(f->sequence, n);
    EXPECT_EQ(f->stamp, f0->stamp + milliseconds(10) * static_cast<int>(n));
    EXPECT_EQ(f->color.bgr, f1->color.bgr) << n;
  }
}

TEST(ExampleCamera, BadParametersAreNamed) {
  ManualClock clock;
  const PluginLibrary lib = testing::examplePlugin();
  try {
    lib.createCamera({{"width", "0"}}, clock);
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(),
                 "driver plugin 'example' could not create a camera: width must be 1..4096, "
                 "got 0");
  }
}

}  // namespace
}  // namespace laserbt::drivers
