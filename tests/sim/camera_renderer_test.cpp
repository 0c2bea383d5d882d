#include "drivers/sim/camera_renderer.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <random>
#include <stdexcept>
#include <string>

#include "drivers/sim/reference_scene.h"

namespace laserbt::drivers::sim {
namespace {

// Camera 0.8 m above the table plane z = 0 looking straight down (image x = base x,
// image y = base -y).
Eigen::Isometry3d downwardCamera(double height) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear().col(0) = Eigen::Vector3d(1, 0, 0);
  X.linear().col(1) = Eigen::Vector3d(0, -1, 0);
  X.linear().col(2) = Eigen::Vector3d(0, 0, -1);
  X.translation() = Eigen::Vector3d(0, 0, height);
  return X;
}

CameraParams downward(double height) {
  CameraParams p;
  p.X_BaseCamera = downwardCamera(height);
  return p;
}

Scene plainPlane(double size_x, double size_y,
                 const Material& m = Material::plain({0.5, 0.5, 0.5})) {
  Scene scene;
  scene.add(Primitive::rectangle(Eigen::Isometry3d::Identity(), size_x, size_y, m));
  return scene;
}

LaserSpot spotAt(const Eigen::Vector3d& p) {
  LaserSpot s;
  s.point = p;
  s.normal = Eigen::Vector3d::UnitZ();
  s.emitter = Eigen::Vector3d(0.6, 0.0, 0.5);
  return s;
}

std::uint16_t depthAt(const RenderedFrame& f, int x, int y) {
  return f.frame.depth.mm[static_cast<std::size_t>(y) * f.frame.depth.width + x];
}

const std::uint8_t* bgrAt(const RenderedFrame& f, int x, int y) {
  return &f.frame.color.bgr[3 * (static_cast<std::size_t>(y) * f.frame.color.width + x)];
}

TEST(CameraRenderer, SameSeedGivesIdenticalBytes) {
  const Scene scene = makeReferenceScene();
  CameraRenderer renderer(CameraParams{});
  LaserSpot spot;
  const auto hit = castRay(scene, spot.emitter, Eigen::Vector3d(0.45, 0.05, 0.0) - spot.emitter);
  ASSERT_TRUE(hit.has_value());
  spot.point = hit->point;
  spot.normal = hit->normal;
  std::mt19937_64 a(42);
  std::mt19937_64 b(42);
  const RenderedFrame fa = renderer.render(scene, spot, a);
  const RenderedFrame fb = renderer.render(scene, spot, b);
  EXPECT_EQ(fa.frame.color.bgr, fb.frame.color.bgr);
  EXPECT_EQ(fa.frame.depth.mm, fb.frame.depth.mm);
  EXPECT_EQ(fa.frame.color.width, 640);
  EXPECT_EQ(fa.frame.color.height, 480);
  EXPECT_EQ(fa.frame.color.bgr.size(), 640u * 480u * 3u);
  std::mt19937_64 c(43);
  const RenderedFrame fc = renderer.render(scene, spot, c);
  EXPECT_NE(fa.frame.color.bgr, fc.frame.color.bgr);
  EXPECT_NE(fa.frame.depth.mm, fc.frame.depth.mm);
}

TEST(CameraRenderer, PlaneAtKnownDepthWithinNoiseBounds) {
  // A 0.4 x 0.3 m plate 0.8 m below the camera: 307.5 x 230.6 px around the image centre.
  const Scene scene = plainPlane(0.4, 0.3);
  SensorNoise noise;
  noise.hole_blobs_mean = 0.0;
  CameraRenderer renderer(downward(0.8), noise);
  std::mt19937_64 rng(7);
  const RenderedFrame f = renderer.render(scene, std::nullopt, rng);
  const double sigma_mm =
      1000.0 * (noise.depth_sigma_constant + noise.depth_sigma_quadratic * 0.64);
  double sum = 0.0;
  double sum2 = 0.0;
  int n = 0;
  for (int y = 130; y <= 350; ++y) {
    for (int x = 170; x <= 470; ++x) {
      const double d = depthAt(f, x, y);
      ASSERT_GT(d, 0.0) << "hole inside the plate at " << x << "," << y;
      ASSERT_LT(std::abs(d - 800.0), 5.0 * sigma_mm + 1.0) << "at " << x << "," << y;
      sum += d;
      sum2 += d * d;
      ++n;
    }
  }
  const double mean = sum / n;
  const double stddev = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(mean, 800.0, 0.2);
  EXPECT_GT(stddev, 0.8 * sigma_mm);
  EXPECT_LT(stddev, 1.2 * sigma_mm);
  // The plate edge at x = 0.2 m projects to column 320 + 615 * 0.25 = 473.75: outside it the
  // rays meet nothing, and the pixel next to the edge is invalidated.
  EXPECT_EQ(depthAt(f, 480, 240), 0);
  EXPECT_EQ(depthAt(f, 474, 240), 0);
  EXPECT_EQ(depthAt(f, 5, 5), 0);
  EXPECT_GT(depthAt(f, 471, 240), 0);
}

TEST(CameraRenderer, NoiseGrowsWithDistance) {
  const Scene scene = plainPlane(4.0, 4.0);
  SensorNoise noise;
  noise.hole_blobs_mean = 0.0;
  const auto spread = [&](double height) {
    CameraRenderer renderer(downward(height), noise);
    std::mt19937_64 rng(3);
    const RenderedFrame f = renderer.render(scene, std::nullopt, rng);
    double sum = 0.0, sum2 = 0.0;
    int n = 0;
    for (int y = 200; y < 280; ++y) {
      for (int x = 280; x < 360; ++x) {
        const double d = depthAt(f, x, y) - 1000.0 * height;
        sum += d;
        sum2 += d * d;
        ++n;
      }
    }
    return std::sqrt(sum2 / n - (sum / n) * (sum / n));
  };
  const double near = spread(0.5);
  const double far = spread(1.5);
  EXPECT_GT(near, 1.0);
  EXPECT_LT(near, 2.2);
  EXPECT_GT(far, 5.0);
  EXPECT_LT(far, 7.5);
}

TEST(CameraRenderer, SpotLabelMatchesSaturatedCoreOnPlainSurface) {
  const Scene scene = plainPlane(2.0, 2.0);
  CameraRenderer renderer(downward(0.9));
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> pos(-0.25, 0.25);
  for (int trial = 0; trial < 8; ++trial) {
    const Eigen::Vector3d p(pos(rng), pos(rng), 0.0);
    const RenderedFrame f = renderer.render(scene, spotAt(p), rng);
    ASSERT_TRUE(f.spot.visible);
    // Independent projection of the spot point.
    const double u = 320.0 + 615.0 * p.x() / 0.9;
    const double v = 240.0 - 615.0 * p.y() / 0.9;
    EXPECT_NEAR(f.spot.x, u, 1e-9);
    EXPECT_NEAR(f.spot.y, v, 1e-9);
    EXPECT_NEAR(f.spot.depth, 0.9, 1e-12);
    // Centroid of the saturated (near white) pixels.
    double cx = 0.0, cy = 0.0;
    int n = 0;
    for (int y = 0; y < 480; ++y) {
      for (int x = 0; x < 640; ++x) {
        const std::uint8_t* c = bgrAt(f, x, y);
        if (c[0] >= 245 && c[1] >= 245 && c[2] >= 245) {
          cx += x;
          cy += y;
          ++n;
        }
      }
    }
    ASSERT_GE(n, 2) << "no saturated core at trial " << trial;
    EXPECT_LE(std::hypot(cx / n - u, cy / n - v), 1.0) << "trial " << trial;
    // The brightest pixel, where saturation makes many pixels equal: the pixel whose 5x5
    // neighbourhood is brightest (ties averaged).
    long best = -1;
    double bx = 0.0, by = 0.0;
    int ties = 0;
    for (int y = 2; y < 478; ++y) {
      for (int x = 2; x < 638; ++x) {
        long sum = 0;
        for (int dy = -2; dy <= 2; ++dy) {
          for (int dx = -2; dx <= 2; ++dx) {
            const std::uint8_t* c = bgrAt(f, x + dx, y + dy);
            sum += c[0] + c[1] + c[2];
          }
        }
        if (sum > best) {
          best = sum;
          bx = x;
          by = y;
          ties = 1;
        } else if (sum == best) {
          bx += x;
          by += y;
          ++ties;
        }
      }
    }
    EXPECT_LE(std::hypot(bx / ties - u, by / ties - v), 1.0) << "trial " << trial;
    // The halo around the core is red: a few pixels out, red clearly dominates.
    const std::uint8_t* ring =
        bgrAt(f, static_cast<int>(std::lround(u)) + 4, static_cast<int>(std::lround(v)));
    EXPECT_GT(ring[2], ring[1] + 30) << "trial " << trial;
  }
}

// SpotLabel::contrast is what the spot adds to the image: the same frame without the spot
// (same generator seed, so the same noise) differs by exactly that much at most.
TEST(CameraRenderer, SpotContrastIsTheLargestRiseTheSpotCauses) {
  const Scene scene = plainPlane(2.0, 2.0);
  CameraRenderer renderer(downward(0.9));
  renderer.setMeasureSpotContrast(true);
  std::mt19937_64 lit_rng(21), unlit_rng(21);
  const RenderedFrame lit = renderer.render(scene, spotAt({0.1, -0.05, 0.0}), lit_rng);
  const RenderedFrame unlit = renderer.render(scene, std::nullopt, unlit_rng);
  ASSERT_TRUE(lit.spot.visible);
  int rise = 0;
  for (std::size_t i = 0; i < lit.frame.color.bgr.size(); ++i) {
    rise = std::max(rise, lit.frame.color.bgr[i] - unlit.frame.color.bgr[i]);
  }
  EXPECT_GT(rise, 50);  // a saturated core on a light grey surface
  EXPECT_DOUBLE_EQ(lit.spot.contrast, rise);
  EXPECT_EQ(unlit.spot.contrast, 0.0);
  // Not measured unless asked for: a simulated camera does not pay the second colour pass.
  CameraRenderer plain(downward(0.9));
  std::mt19937_64 plain_rng(21);
  const RenderedFrame f = plain.render(scene, spotAt({0.1, -0.05, 0.0}), plain_rng);
  EXPECT_TRUE(f.spot.visible);
  EXPECT_EQ(f.spot.contrast, 0.0);
  EXPECT_EQ(f.frame.color.bgr, lit.frame.color.bgr);
}

// On a surface already at the white level the camera cannot record the spot: its centre is in
// view (visible) but the contrast is 0, which is how the datasets tell it apart.
TEST(CameraRenderer, SpotOnAnOverexposedSurfaceHasNoContrast) {
  Scene scene = plainPlane(2.0, 2.0, Material::white());
  scene.lighting.exposure = 20.0;
  CameraParams params = downward(0.9);
  SensorNoise quiet;
  quiet.color_noise_sigma = 0.0;
  CameraRenderer renderer(params, quiet);
  renderer.setMeasureSpotContrast(true);
  std::mt19937_64 rng(3);
  const RenderedFrame f = renderer.render(scene, spotAt({0.0, 0.0, 0.0}), rng);
  EXPECT_TRUE(f.spot.visible);
  EXPECT_EQ(f.spot.contrast, 0.0);
  EXPECT_EQ(f.frame.color.bgr[3 * (240 * 640 + 320)], 255);
}

TEST(CameraRenderer, SpotIsSmallerFartherAway) {
  const Scene scene = plainPlane(4.0, 4.0);
  const auto bright = [&](double height) {
    CameraRenderer renderer(downward(height));
    std::mt19937_64 rng(5);
    const RenderedFrame f = renderer.render(scene, spotAt({0.0, 0.0, 0.0}), rng);
    int n = 0;
    for (std::size_t i = 0; i + 2 < f.frame.color.bgr.size(); i += 3) {
      if (f.frame.color.bgr[i + 2] >= 250) ++n;  // red saturated: core and inner halo
    }
    return n;
  };
  EXPECT_GT(bright(0.5), bright(1.5));
}

TEST(CameraRenderer, SpotHiddenBehindObjectIsNotVisible) {
  Scene scene = plainPlane(2.0, 2.0);
  // A plate 0.3 m above the spot hides it from the camera but not from the laser (lit from
  // the side).
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(0, 0, 0.3);
  scene.add(Primitive::box(X, {0.1, 0.1, 0.01}, Material::white()));
  CameraRenderer renderer(downward(0.9));
  renderer.setMeasureSpotContrast(true);
  std::mt19937_64 rng(1);
  LaserSpot spot = spotAt({0.0, 0.0, 0.0});
  spot.emitter = Eigen::Vector3d(1.0, 0.0, 0.1);
  const RenderedFrame f = renderer.render(scene, spot, rng);
  EXPECT_FALSE(f.spot.visible);
  EXPECT_EQ(f.spot.contrast, 0.0);
  EXPECT_NEAR(f.spot.x, 320.0, 1e-9);
  // Nothing saturated in the image: the spot is drawn only where the camera sees it.
  int saturated = 0;
  for (std::size_t i = 0; i + 2 < f.frame.color.bgr.size(); i += 3) {
    if (f.frame.color.bgr[i + 1] >= 250) ++saturated;
  }
  EXPECT_EQ(saturated, 0);
}

TEST(CameraRenderer, BeamBlockedOutOfViewDrawsNoSpot) {
  Scene scene = plainPlane(2.0, 2.0);
  // A box next to the emitter, far outside the image, cuts the beam.
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(0.55, 0.0, 0.46);
  scene.add(Primitive::box(X, {0.05, 0.05, 0.05}, Material::white()));
  CameraRenderer renderer(downward(0.9));
  const auto box_px = renderer.project({0.55, 0.0, 0.46});
  ASSERT_TRUE(box_px.has_value());
  ASSERT_GT(box_px->x(), 700.0);  // out of the 640 px wide image
  std::mt19937_64 rng(1);
  const RenderedFrame f = renderer.render(scene, spotAt({0.0, 0.0, 0.0}), rng);
  int saturated = 0;
  for (std::size_t i = 0; i + 2 < f.frame.color.bgr.size(); i += 3) {
    if (f.frame.color.bgr[i + 1] >= 250) ++saturated;
  }
  EXPECT_EQ(saturated, 0);
}

TEST(CameraRenderer, LaserOffAndOutOfViewGiveNoLabel) {
  const Scene scene = plainPlane(6.0, 6.0);
  CameraRenderer renderer(downward(0.9));
  std::mt19937_64 rng(1);
  EXPECT_FALSE(renderer.render(scene, std::nullopt, rng).spot.visible);
  const RenderedFrame out = renderer.render(scene, spotAt({2.0, 0.0, 0.0}), rng);
  EXPECT_FALSE(out.spot.visible);
  EXPECT_GT(out.spot.x, 640.0);
}

TEST(CameraRenderer, MotionBlurDrawsAStreakAlongTheMotion) {
  const Scene scene = plainPlane(2.0, 2.0);
  CameraRenderer renderer(downward(0.9));
  std::mt19937_64 rng(2);
  LaserSpot spot = spotAt({0.0, 0.0, 0.0});
  spot.blur = Eigen::Vector3d(0.04, 0.0, 0.0);  // 27 px along image x
  const RenderedFrame f = renderer.render(scene, spot, rng);
  int xmin = 640, xmax = -1, ymin = 480, ymax = -1;
  for (int y = 0; y < 480; ++y) {
    for (int x = 0; x < 640; ++x) {
      if (bgrAt(f, x, y)[2] >= 250) {
        xmin = std::min(xmin, x);
        xmax = std::max(xmax, x);
        ymin = std::min(ymin, y);
        ymax = std::max(ymax, y);
      }
    }
  }
  ASSERT_GE(xmax, 0);
  EXPECT_GT(xmax - xmin, 20);
  EXPECT_LT(ymax - ymin, 10);
  EXPECT_NEAR(0.5 * (xmin + xmax), f.spot.x, 2.0);
}

TEST(CameraRenderer, DepthStepsAreInvalidAndHolesAreZero) {
  Scene scene = plainPlane(2.0, 2.0);
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(0, 0, 0.1);
  scene.add(Primitive::box(X, {0.2, 0.2, 0.2}, Material::white()));  // top at 0.2 m
  SensorNoise noise;
  noise.hole_blobs_mean = 0.0;
  noise.spot_hole_probability = 0.0;
  CameraRenderer renderer(downward(0.9), noise);
  std::mt19937_64 rng(4);
  const RenderedFrame f = renderer.render(scene, std::nullopt, rng);
  // Box top (z = 0.7 m from the camera) spans columns 320 +- 615 * 0.1 / 0.7 = +-87.9; the
  // table beyond it is at 0.9 m. The step pixels read 0, pixels either side read their depth.
  EXPECT_NEAR(depthAt(f, 320, 240), 700, 10);
  EXPECT_NEAR(depthAt(f, 420, 240), 900, 15);
  int zeros_on_step = 0;
  for (int x = 400; x <= 412; ++x) zeros_on_step += depthAt(f, x, 240) == 0 ? 1 : 0;
  EXPECT_GE(zeros_on_step, 1);
  EXPECT_GT(depthAt(f, 395, 240), 0);
  EXPECT_GT(depthAt(f, 415, 240), 0);

  // With many random blobs, some pixels on the flat plate are zero.
  SensorNoise holes;
  holes.hole_blobs_mean = 30.0;
  CameraRenderer holey(downward(0.9), holes);
  const RenderedFrame h = holey.render(plainPlane(4.0, 4.0), std::nullopt, rng);
  int zero = 0;
  for (std::uint16_t d : h.frame.depth.mm) zero += d == 0 ? 1 : 0;
  EXPECT_GT(zero, 200);
  EXPECT_LT(zero, 640 * 480 / 4);
}

TEST(CameraRenderer, SpotHoleCoversTheSpotCentre) {
  SensorNoise noise;
  noise.hole_blobs_mean = 0.0;
  noise.spot_hole_probability = 1.0;
  CameraRenderer renderer(downward(0.9), noise);
  std::mt19937_64 rng(9);
  const RenderedFrame f = renderer.render(plainPlane(2.0, 2.0), spotAt({0.1, 0.05, 0.0}), rng);
  ASSERT_TRUE(f.spot.visible);
  EXPECT_EQ(
      depthAt(f, static_cast<int>(std::lround(f.spot.x)), static_cast<int>(std::lround(f.spot.y))),
      0);
  noise.spot_hole_probability = 0.0;
  CameraRenderer clean(downward(0.9), noise);
  const RenderedFrame g = clean.render(plainPlane(2.0, 2.0), spotAt({0.1, 0.05, 0.0}), rng);
  EXPECT_GT(
      depthAt(g, static_cast<int>(std::lround(g.spot.x)), static_cast<int>(std::lround(g.spot.y))),
      0);
}

TEST(CameraRenderer, NoiseDisabledGivesExactDepth) {
  SensorNoise off;
  off.enabled = false;
  CameraRenderer renderer(downward(0.75), off);
  std::mt19937_64 rng(1);
  const RenderedFrame f = renderer.render(plainPlane(4.0, 4.0), std::nullopt, rng);
  for (std::uint16_t d : f.frame.depth.mm) ASSERT_EQ(d, 750);
}

TEST(CameraRenderer, ProjectMatchesIntrinsics) {
  CameraRenderer renderer(downward(1.0));
  const auto px = renderer.project({0.1, 0.2, 0.0});
  ASSERT_TRUE(px.has_value());
  EXPECT_NEAR(px->x(), 320.0 + 61.5, 1e-9);
  EXPECT_NEAR(px->y(), 240.0 - 123.0, 1e-9);
  EXPECT_FALSE(renderer.project({0.0, 0.0, 2.0}).has_value());
}

TEST(CameraRenderer, RejectsBadParametersWithValues) {
  CameraParams bad;
  bad.intrinsics.width = 0;
  try {
    CameraRenderer r(bad);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("image size 0x480"), std::string::npos) << e.what();
  }
  CameraParams depth;
  depth.min_depth = 2.0;
  depth.max_depth = 1.0;
  try {
    CameraRenderer r(depth);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("min_depth 2 m, max_depth 1 m"), std::string::npos)
        << e.what();
  }
}

TEST(CameraRenderer, MissingImageTextureThrows) {
  Scene scene = plainPlane(1.0, 1.0, Material::printed(3));
  CameraRenderer renderer(downward(1.0));
  std::mt19937_64 rng(1);
  try {
    renderer.render(scene, std::nullopt, rng);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("image index 3 is not in the scene's 0 images"),
              std::string::npos)
        << e.what();
  }
}

// A lamp that flickers under a rolling shutter: the rows given half the gain look exactly as
// the scene does under half the room's light, the LED and the laser in them included (neither
// is room light); the other rows look as under the full light.
TEST(CameraRenderer, RowGainScalesTheRoomsLightButNotLedsOrTheLaser) {
  Scene full = plainPlane(3.0, 3.0, Material::glossy({0.6, 0.5, 0.4}));
  full.add(Primitive::sphere({-0.1, 0.1, 0.004}, 0.004, Material::led({2.0, 0.1, 0.1})));
  full.add(Primitive::sphere({0.1, -0.1, 0.004}, 0.004, Material::led({0.1, 2.0, 0.1})));
  Scene half = full;
  half.lighting.ambient *= 0.5;
  half.lighting.key *= 0.5;
  SensorNoise quiet;
  quiet.enabled = false;
  CameraRenderer renderer(downward(0.9), quiet);
  const int H = renderer.params().intrinsics.height;
  const int W = renderer.params().intrinsics.width;
  Scene banded = full;
  banded.lighting.row_gain.assign(static_cast<std::size_t>(H), 1.0);
  for (int y = 0; y < H / 2; ++y) banded.lighting.row_gain[static_cast<std::size_t>(y)] = 0.5;
  const LaserSpot spot = spotAt({0.05, 0.08, 0.0});  // in the upper half (image y = -base y)
  std::mt19937_64 r1(5), r2(5), r3(5);
  const RenderedFrame a = renderer.render(banded, spot, r1);
  const RenderedFrame f = renderer.render(full, spot, r2);
  const RenderedFrame h = renderer.render(half, spot, r3);
  ASSERT_TRUE(a.spot.visible);
  ASSERT_LT(a.spot.y, H / 2 - 10);
  // Rows 1 away from the boundary still mix the two through the optics' blur.
  int upper_diff = 0, lower_diff = 0, upper_vs_full = 0;
  for (int y = 0; y < H; ++y) {
    if (std::abs(y - H / 2) <= 1) continue;
    for (int x = 0; x < W; ++x) {
      for (int c = 0; c < 3; ++c) {
        const std::size_t i = 3 * (static_cast<std::size_t>(y) * W + x) + c;
        const int d_half = std::abs(a.frame.color.bgr[i] - h.frame.color.bgr[i]);
        const int d_full = std::abs(a.frame.color.bgr[i] - f.frame.color.bgr[i]);
        if (y < H / 2) {
          upper_diff = std::max(upper_diff, d_half);
          upper_vs_full = std::max(upper_vs_full, d_full);
        } else {
          lower_diff = std::max(lower_diff, d_full);
        }
      }
    }
  }
  EXPECT_LE(upper_diff, 1);  // float rounding of (a + b) / 2 against a / 2 + b / 2
  EXPECT_LE(lower_diff, 1);
  EXPECT_GT(upper_vs_full, 30);
  // The laser's core is as bright as without the band: it is not room light.
  const std::uint8_t* core = bgrAt(a, static_cast<int>(std::lround(a.spot.x)),
                                   static_cast<int>(std::lround(a.spot.y)));
  EXPECT_EQ(core[2], 255);
  // Depth does not see the light at all.
  EXPECT_EQ(a.frame.depth.mm, f.frame.depth.mm);
  // An empty row_gain is a gain of 1 everywhere.
  Scene ones = full;
  ones.lighting.row_gain.assign(static_cast<std::size_t>(H), 1.0);
  std::mt19937_64 r5(5);
  EXPECT_EQ(renderer.render(ones, spot, r5).frame.color.bgr, f.frame.color.bgr);
}

TEST(CameraRenderer, RowGainOfTheWrongSizeOrNegativeIsRefused) {
  CameraRenderer renderer(downward(1.0));
  Scene scene = plainPlane(1.0, 1.0);
  std::mt19937_64 rng(1);
  scene.lighting.row_gain.assign(10, 1.0);
  try {
    renderer.render(scene, std::nullopt, rng);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("one gain >= 0 per image row (480), got 10 entries"),
              std::string::npos)
        << e.what();
  }
  scene.lighting.row_gain.assign(480, 1.0);
  scene.lighting.row_gain[7] = -0.1;
  try {
    renderer.render(scene, std::nullopt, rng);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("one of them negative or NaN"), std::string::npos)
        << e.what();
  }
}

TEST(CameraRenderer, ReferenceCameraSeesWorkspaceAndKeyboard) {
  CameraRenderer renderer(CameraParams{});
  for (const Eigen::Vector3d& p :
       {Eigen::Vector3d(0.15, -0.35, 0.0), Eigen::Vector3d(0.75, -0.35, 0.0),
        Eigen::Vector3d(0.15, 0.35, 0.0), Eigen::Vector3d(0.75, 0.35, 0.0),
        Eigen::Vector3d(0.45, 0.50, 0.0)}) {
    const auto px = renderer.project(p);
    ASSERT_TRUE(px.has_value());
    EXPECT_GT(px->x(), 0.0) << p.transpose();
    EXPECT_LT(px->x(), 640.0) << p.transpose();
    EXPECT_GT(px->y(), 0.0) << p.transpose();
    EXPECT_LT(px->y(), 480.0) << p.transpose();
  }
}

}  // namespace
}  // namespace laserbt::drivers::sim
