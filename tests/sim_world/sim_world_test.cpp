#include "drivers/sim/world/sim_world.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>

#include "world_fixture.h"

namespace laserbt::drivers::sim::world {
namespace {

using std::chrono::milliseconds;
using std::chrono::seconds;
using testing::gantryGeometry;
using testing::gantryWorldParams;
using testing::referenceWorld;
using testing::run;

TEST(SimWorld, FastModeSpotLandsOnTheTarget) {
  SimWorldParams p = gantryWorldParams();
  p.fast.position_noise = 0.0;
  SimWorld world(referenceWorld(), p, gantryGeometry);
  const Eigen::Vector3d target(0.45, -0.05, 0.0);
  world.user().turnTo(UserTarget::toward(target), world.clock().now());
  run(world, seconds(2));
  const SpotSample s = world.latestSpot();
  ASSERT_TRUE(s.visible);
  EXPECT_EQ(s.surface, SurfaceKind::kTable);
  EXPECT_EQ(s.stamp, world.clock().now());
  EXPECT_EQ(s.sequence, 60u);  // 2 s at 30 Hz
  // Tremor of 3 mrad per axis at about 0.7 m: a few millimetres.
  EXPECT_LT((s.point - target).norm(), 0.005);
  const auto px = world.project(s.point);
  ASSERT_TRUE(px.has_value());
  EXPECT_NEAR(s.pixel.x(), px->x(), 1e-9);
  EXPECT_GT(s.pixel.x(), 0.0);
  EXPECT_LT(s.pixel.x(), 640.0);
}

TEST(SimWorld, PositionNoiseHasTheConfiguredSpread) {
  SimWorldParams p = gantryWorldParams(3);
  p.fast.position_noise = 0.004;
  p.user.tremor_amplitude = 0.0;
  SimWorld world(referenceWorld(), p, gantryGeometry);
  run(world, milliseconds(100));
  double sum2 = 0.0;
  int n = 0;
  std::uint64_t last = 0;
  for (int i = 0; i < 3000; ++i) {
    world.step(milliseconds(10));
    const SpotSample s = world.latestSpot();
    if (s.sequence == last) continue;
    last = s.sequence;
    ASSERT_TRUE(s.visible);
    sum2 += (s.point - s.true_point).squaredNorm();
    ++n;
  }
  const double sigma = std::sqrt(sum2 / (3.0 * n));
  EXPECT_NEAR(sigma, 0.004, 0.0004) << n << " samples";
}

TEST(SimWorld, ReferenceCameraSeesTheKeyboardAndTheObjects) {
  SimWorld world(referenceWorld(), gantryWorldParams(), gantryGeometry);
  auto inImage = [&](const Eigen::Vector3d& p) {
    const auto px = world.project(p);
    return px && px->x() >= 0 && px->x() < 640 && px->y() >= 0 && px->y() < 480;
  };
  for (const KeyboardButtonSpec& b : world.description().keyboard.buttons) {
    EXPECT_TRUE(inImage(world.description().buttonCenter(b.name))) << b.name;
  }
  for (const WorldObject& o : world.description().objects) {
    EXPECT_TRUE(inImage(o.X_BaseObject.translation())) << o.name;
  }
}

TEST(SimWorld, PointingOffTheTableOrIntoTheAirGivesNoSpot) {
  SimWorld world(referenceWorld(), gantryWorldParams(), gantryGeometry);
  world.user().turnTo(UserTarget::offTable(), world.clock().now());
  run(world, seconds(3));
  EXPECT_EQ(world.laserHit().surface, SurfaceKind::kRoom);
  EXPECT_FALSE(world.latestSpot().visible);
  world.user().turnTo(UserTarget::lookAway(), world.clock().now());
  run(world, seconds(3));
  EXPECT_EQ(world.laserHit().surface, SurfaceKind::kNone);
  EXPECT_FALSE(world.latestSpot().visible);
  EXPECT_GT(world.latestSpot().sequence, 0u);  // samples keep coming, without a spot
}

TEST(SimWorld, LookingAtEachButtonPutsAVisibleSpotOnIt) {
  SimWorldParams p = gantryWorldParams();
  p.fast.position_noise = 0.0;
  SimWorld world(referenceWorld(), p, gantryGeometry);
  const KeyboardSpec& kb = world.description().keyboard;
  for (const KeyboardButtonSpec& b : kb.buttons) {
    world.user().turnTo(UserTarget::onButton(b.name), world.clock().now());
    run(world, seconds(3));
    const SpotSample s = world.latestSpot();
    EXPECT_EQ(s.surface, SurfaceKind::kKeyboard) << b.name;
    EXPECT_TRUE(s.visible) << b.name;  // nothing hides the keyboard from the pole camera
    const Eigen::Vector3d local = kb.X_BaseKeyboard.inverse() * s.true_point;
    EXPECT_LT(std::abs(local.x() - b.center.x()), b.width / 2) << b.name;
    EXPECT_LT(std::abs(local.y() - b.center.y()), b.height / 2) << b.name;
  }
}

TEST(SimWorld, ObjectsAndTheArmCatchTheLaser) {
  SimWorld world(referenceWorld(), gantryWorldParams(), gantryGeometry);
  const Eigen::Vector3d cap =
      world.description().find("bottle")->X_BaseObject.translation() + Eigen::Vector3d(0, 0, 0.225);
  world.user().turnTo(UserTarget::toward(cap - Eigen::Vector3d(0, 0, 0.05)), world.clock().now());
  run(world, seconds(2));
  EXPECT_EQ(world.laserHit().surface, SurfaceKind::kObject);
  EXPECT_EQ(world.objects().name(world.laserHit().object), "bottle");
  // Drive the gantry down so its column cuts the beam toward the table centre.
  world.user().turnTo(UserTarget::toward({0.45, 0.0, 0.0}), world.clock().now());
  ASSERT_EQ(world.arm().commandPositions({{0.6, 0.0, 0.02, 0, 0, 0}, seconds(2)}),
            CommandStatus::kAccepted);
  run(world, seconds(3));
  EXPECT_EQ(world.laserHit().surface, SurfaceKind::kArm);
  EXPECT_EQ(world.latestSpot().surface, SurfaceKind::kArm);
  // The spot is on the column's side facing the user, which the pole camera (at x = 0.4)
  // cannot see: no spot is reported.
  EXPECT_FALSE(world.latestSpot().visible);
}

TEST(SimWorld, GripperPicksTheBottleByItsCapAndPutsItBack) {
  SimWorld world(referenceWorld(), gantryWorldParams(), gantryGeometry);
  const int bottle = world.objects().find("bottle");
  const Eigen::Vector3d base = world.objects().pose(bottle).translation();
  SimArm& arm = world.arm();
  // Above the cap, then down so the tips are 5 mm below its top.
  ASSERT_EQ(arm.commandPositions({{base.x(), base.y(), 0.30, 0, 0, 0}, seconds(2)}),
            CommandStatus::kAccepted);
  run(world, milliseconds(2500));
  ASSERT_EQ(arm.commandPositions({{base.x(), base.y(), 0.22, 0, 0, 0}, seconds(1)}),
            CommandStatus::kAccepted);
  run(world, milliseconds(1500));
  ASSERT_EQ(world.gripper().close(0.5), CommandStatus::kAccepted);
  run(world, seconds(1));
  ASSERT_TRUE(world.gripper().state().holding);
  EXPECT_NEAR(world.gripper().state().position, 0.032, 1e-6);
  // Lift and carry it 20 cm along -y.
  ASSERT_EQ(arm.commandPositions({{base.x(), base.y() - 0.2, 0.35, 0, 0, 0}, seconds(2)}),
            CommandStatus::kAccepted);
  run(world, milliseconds(3000));
  const Eigen::Vector3d carried = world.objects().pose(bottle).translation();
  EXPECT_NEAR(carried.y(), base.y() - 0.2, 2e-3);
  EXPECT_NEAR(carried.z(), 0.13, 2e-3);
  ASSERT_EQ(world.gripper().open(), CommandStatus::kAccepted);
  run(world, milliseconds(50));
  EXPECT_NEAR(world.objects().pose(bottle).translation().z(), 0.0, 1e-9);
  EXPECT_NEAR(world.objects().pose(bottle).translation().y(), base.y() - 0.2, 2e-3);
  EXPECT_FALSE(world.gripper().state().holding);
}

TEST(SimWorld, SameSeedSameRunOtherSeedOtherRun) {
  auto trace = [](std::uint64_t seed) {
    SimWorldParams p = gantryWorldParams(seed);
    p.fast.dropout_probability = 0.1;
    SimWorld world(referenceWorld(), p, gantryGeometry);
    world.user().setScript({{milliseconds(200), UserTarget::toward({0.5, 0.1, 0.0})},
                            {milliseconds(1500), UserTarget::onButton("x_plus")},
                            {milliseconds(3000), UserTarget::lookAway()}});
    std::vector<double> out;
    for (int i = 0; i < 400; ++i) {
      world.step(milliseconds(10));
      const SpotSample s = world.latestSpot();
      out.push_back(s.visible ? s.point.x() + 10 * s.point.y() : -1.0);
    }
    return out;
  };
  EXPECT_EQ(trace(11), trace(11));
  EXPECT_NE(trace(11), trace(12));
}

TEST(SimWorld, DropoutRemovesAboutTheConfiguredShare) {
  SimWorldParams p = gantryWorldParams(5);
  p.fast.dropout_probability = 0.25;
  SimWorld world(referenceWorld(), p, gantryGeometry);
  int frames = 0, visible = 0;
  std::uint64_t last = 0;
  for (int i = 0; i < 6000; ++i) {
    world.step(milliseconds(10));
    const SpotSample s = world.latestSpot();
    if (s.sequence == last) continue;
    last = s.sequence;
    ++frames;
    visible += s.visible ? 1 : 0;
  }
  EXPECT_EQ(frames, 1800);
  EXPECT_NEAR(1.0 - static_cast<double>(visible) / frames, 0.25, 0.03);
}

TEST(SimWorld, ArmGeometryFollowsTheArm) {
  SimWorld world(referenceWorld(), gantryWorldParams(), gantryGeometry);
  world.arm().commandPositions({{0.4, 0.1, 0.3, 0.5, 0, 0}, seconds(1)});
  run(world, seconds(2));
  const ArmGeometry g = world.armGeometry();
  EXPECT_TRUE(g.X_BaseTool.translation().isApprox(Eigen::Vector3d(0.4, 0.1, 0.3), 1e-3));
  ASSERT_EQ(g.links.size(), 1u);
  // Floor, wall, table, keyboard, 11 object parts, one link capsule, two jaws.
  EXPECT_EQ(world.scene().primitives.size(), 4u + 11u + 1u + 2u);
}

TEST(SimWorld, ParamsFromWorldTakeTheFileSettings) {
  WorldDescription w = referenceWorld();
  w.user.tremor_amplitude = 0.001;
  w.spot = {0.003, 0.2};
  const SimWorldParams p = paramsFromWorld(w);
  EXPECT_DOUBLE_EQ(p.user.tremor_amplitude, 0.001);
  EXPECT_DOUBLE_EQ(p.fast.position_noise, 0.003);
  EXPECT_DOUBLE_EQ(p.fast.dropout_probability, 0.2);
  EXPECT_EQ(p.mode, SpotMode::kFast);
}

TEST(SimWorld, RejectsAnEmptyGeometryFunction) {
  try {
    SimWorld world(referenceWorld(), gantryWorldParams(), ArmGeometryFn{});
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "SimWorld: the arm geometry function is empty");
  }
  SimWorldParams p = gantryWorldParams();
  p.fast.dropout_probability = 1.5;
  EXPECT_THROW(SimWorld(referenceWorld(), p, gantryGeometry), std::invalid_argument);
  WorldDescription w = referenceWorld();
  w.camera.frame_rate_hz = 0.0;
  try {
    SimWorld world(w, gantryWorldParams(), gantryGeometry);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "SimWorld: camera frame_rate_hz must be > 0, got 0.000000");
  }
}

}  // namespace
}  // namespace laserbt::drivers::sim::world
