#include "drivers/sim/world/sim_camera.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>

#include "world_fixture.h"

namespace laserbt::drivers::sim::world {
namespace {

using std::chrono::milliseconds;
using testing::gantryGeometry;

SimWorldParams renderedParams() {
  SimWorldParams p = testing::gantryWorldParams();
  p.mode = SpotMode::kRendered;
  return p;
}

TEST(SimCamera, FramesCarryIncreasingStampsAndSequenceNumbers) {
  SimWorld world(testing::referenceWorld(true), renderedParams(), gantryGeometry);
  SimCamera& camera = world.camera();
  EXPECT_FALSE(camera.grab(milliseconds(100)).has_value());  // nothing before the first frame
  std::vector<RgbdFrame> frames;
  for (int i = 0; i < 25; ++i) {
    world.step(milliseconds(10));
    if (auto f = camera.grab(milliseconds(0))) frames.push_back(std::move(*f));
    EXPECT_FALSE(camera.grab(milliseconds(0)).has_value());  // no new frame until the next step
  }
  ASSERT_GE(frames.size(), 7u);  // 250 ms at 30 Hz
  ASSERT_LE(frames.size(), 9u);
  for (std::size_t i = 0; i < frames.size(); ++i) {
    EXPECT_EQ(frames[i].color.width, 160);
    EXPECT_EQ(frames[i].depth.mm.size(), 160u * 120u);
    EXPECT_EQ(frames[i].intrinsics.fx, 153.75);
    if (i == 0) continue;
    EXPECT_GT(frames[i].stamp, frames[i - 1].stamp);
    EXPECT_GT(frames[i].sequence, frames[i - 1].sequence);
    // About one period apart (a frame is taken at the first world step past its frame time).
    EXPECT_NEAR(toSeconds(frames[i].stamp - frames[i - 1].stamp), 1.0 / 30, 0.011);
  }
  EXPECT_EQ(camera.info().frame_rate_hz, 30.0);
  EXPECT_EQ(camera.info().intrinsics.width, 160);
}

TEST(SimCamera, OnlyTheNewestFrameIsDelivered) {
  SimWorld world(testing::referenceWorld(true), renderedParams(), gantryGeometry);
  testing::run(world, milliseconds(200));  // about 6 frame times, none grabbed
  auto f = world.camera().grab(milliseconds(0));
  ASSERT_TRUE(f.has_value());
  EXPECT_EQ(f->sequence, 6u);
  EXPECT_EQ(f->stamp, world.clock().now());
  EXPECT_FALSE(world.camera().grab(milliseconds(0)).has_value());
}

TEST(SimCamera, FrozenCameraDeliversNothingNew) {
  SimWorld world(testing::referenceWorld(true), renderedParams(), gantryGeometry);
  testing::run(world, milliseconds(100));
  auto before = world.camera().grab(milliseconds(0));
  ASSERT_TRUE(before.has_value());
  world.camera().freeze(true);
  EXPECT_TRUE(world.camera().frozen());
  for (int i = 0; i < 30; ++i) {
    world.step(milliseconds(10));
    EXPECT_FALSE(world.camera().grab(milliseconds(50)).has_value());
  }
  world.camera().freeze(false);
  testing::run(world, milliseconds(40));
  auto after = world.camera().grab(milliseconds(0));
  ASSERT_TRUE(after.has_value());
  EXPECT_GE(after->sequence, before->sequence + 9);  // the frozen frames are skipped, not replayed
  EXPECT_GT(after->stamp, before->stamp + milliseconds(300));
}

TEST(SimCamera, RepeatedPictureKeepsFramesComingWithTheLastPicture) {
  SimWorld world(testing::referenceWorld(true), renderedParams(), gantryGeometry);
  testing::run(world, milliseconds(100));
  auto before = world.camera().grab(milliseconds(0));
  ASSERT_TRUE(before.has_value());
  world.camera().repeatPicture(true);
  std::uint64_t last = before->sequence;
  int repeats = 0;
  for (int i = 0; i < 20; ++i) {
    world.step(milliseconds(10));
    if (auto f = world.camera().grab(milliseconds(0))) {
      EXPECT_GT(f->sequence, last);
      last = f->sequence;
      EXPECT_EQ(f->color.bgr, before->color.bgr);
      EXPECT_EQ(f->depth.mm, before->depth.mm);
      ++repeats;
    }
  }
  EXPECT_GE(repeats, 5);
  world.camera().repeatPicture(false);
  testing::run(world, milliseconds(40));
  auto after = world.camera().grab(milliseconds(0));
  ASSERT_TRUE(after.has_value());
  EXPECT_NE(after->color.bgr, before->color.bgr);  // rendered again, with fresh noise
}

TEST(SimCamera, RenderedSpotMatchesTheLaserHit) {
  WorldDescription w = testing::referenceWorld(true);
  SimWorldParams p = renderedParams();
  p.camera_noise.enabled = false;
  p.user.tremor_amplitude = 0.0;
  SimWorld world(w, p, gantryGeometry);
  testing::run(world, milliseconds(100));
  auto f = world.camera().grab(milliseconds(0));
  ASSERT_TRUE(f.has_value());
  const SpotLabel label = world.camera().lastLabel();
  ASSERT_TRUE(label.visible);
  const auto px = world.project(world.laserHit().point);
  ASSERT_TRUE(px.has_value());
  EXPECT_NEAR(label.x, px->x(), 1e-6);
  EXPECT_NEAR(label.y, px->y(), 1e-6);
  // The spot saturates the colour image at its centre.
  const int x = static_cast<int>(std::lround(label.x)), y = static_cast<int>(std::lround(label.y));
  const std::uint8_t red = f->color.bgr[3 * (y * 160 + x) + 2];
  EXPECT_GT(red, 240);
}

TEST(SimCamera, SameSeedSameFrames) {
  auto frame = [](std::uint64_t seed) {
    SimWorldParams p = renderedParams();
    p.seed = seed;
    SimWorld world(testing::referenceWorld(true), p, gantryGeometry);
    testing::run(world, milliseconds(100));
    return world.camera().grab(milliseconds(0)).value();
  };
  const RgbdFrame a = frame(4), b = frame(4), c = frame(5);
  EXPECT_EQ(a.color.bgr, b.color.bgr);
  EXPECT_EQ(a.depth.mm, b.depth.mm);
  EXPECT_NE(a.color.bgr, c.color.bgr);  // sensor noise and tremor differ
}

TEST(SimCamera, ArmLinksFromTheKinematicsAreRendered) {
  SimWorldParams p = renderedParams();
  p.camera_noise.enabled = false;
  p.arm.initial_position = {0.45, 0.0, 0.2, 0.0, 0.0, 0.0};  // column from z 0.26 up to 0.8
  SimWorld world(testing::referenceWorld(true), p, gantryGeometry);
  testing::run(world, milliseconds(40));
  const RgbdFrame f = world.camera().grab(milliseconds(0)).value();
  const Eigen::Vector3d surface(0.45, -0.02, 0.45);  // column side facing the camera
  const auto px = world.project(surface);
  ASSERT_TRUE(px.has_value());
  const int x = static_cast<int>(std::lround(px->x())), y = static_cast<int>(std::lround(px->y()));
  const double z = (world.cameraParams().X_BaseCamera.inverse() * surface).z();
  EXPECT_NEAR(f.depth.mm[y * 160 + x] / 1000.0, z, 0.01);
}

TEST(SimCamera, GrabsFromAnotherThreadWhileTheWorldSteps) {
  SimWorld world(testing::referenceWorld(true), renderedParams(), gantryGeometry);
  std::atomic<bool> done{false};
  std::vector<std::uint64_t> sequences;
  std::thread camera_thread([&] {
    bool last = false;
    while (!last) {
      last = done.load();  // one more grab after the world stopped
      if (auto f = world.camera().grab(milliseconds(0))) sequences.push_back(f->sequence);
      std::this_thread::yield();
    }
  });
  for (int i = 0; i < 60; ++i) {
    world.step(milliseconds(10));
    world.arm().commandVelocities({{0.05, 0.0, 0.0, 0.0, 0.0, 0.0}, world.clock().now(), {}});
    std::this_thread::yield();
  }
  done = true;
  camera_thread.join();
  ASSERT_FALSE(sequences.empty());
  for (std::size_t i = 1; i < sequences.size(); ++i) EXPECT_GT(sequences[i], sequences[i - 1]);
  EXPECT_LE(sequences.back(), 18u);  // 0.6 s at 30 Hz
}

TEST(SimCamera, RejectsANonPositiveFrameRate) {
  SimCameraParams p;
  p.frame_rate_hz = 0.0;
  try {
    SimCamera camera(p, Scene{});
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "SimCamera: frame_rate_hz must be > 0, got 0.000000");
  }
}

}  // namespace
}  // namespace laserbt::drivers::sim::world
