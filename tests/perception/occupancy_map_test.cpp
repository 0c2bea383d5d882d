#include "perception/occupancy_map.h"

#include <gtest/gtest.h>

#include <cmath>

namespace laserbt::perception {
namespace {

// A synthetic view from a camera at `origin`: a table at z = 0 (x 0..0.8, y -0.4..0.4) sampled
// every 1 cm, and optionally a 10 cm box standing on it at (0.4, 0.0).
Points scene(bool with_box) {
  Points pts;
  for (int i = 0; i <= 80; ++i) {
    for (int j = -40; j <= 40; ++j) {
      const float x = 0.01f * i, y = 0.01f * j;
      const bool under_box = std::abs(x - 0.4f) < 0.05f && std::abs(y) < 0.05f;
      if (with_box && under_box) continue;
      pts.push_back({x, y, 0.001f});
    }
  }
  if (with_box) {
    for (int i = -5; i <= 5; ++i) {
      for (int j = -5; j <= 5; ++j) {
        pts.push_back({0.4f + 0.01f * i, 0.01f * j, 0.1f});                          // top
        for (int k = 0; k <= 10; ++k) pts.push_back({0.35f, 0.01f * j, 0.01f * k});  // near side
      }
    }
  }
  return pts;
}

const Eigen::Vector3d kCamera(0.0, 0.0, 0.9);  // above the robot base, looking across

TEST(OccupancyMap, ObjectAppearsAndDisappearsWithinASecond) {
  OccupancyMap map;  // 2 cm, 3 clearing phases
  for (int f = 0; f < 30; ++f) map.update(scene(false), kCamera);
  EXPECT_EQ(map.state({0.41, 0.01, 0.09}), CellState::kFree);
  EXPECT_EQ(map.state({0.41, 0.01, 0.001}), CellState::kOccupied);

  int frames_to_appear = -1;
  for (int f = 0; f < 30 && frames_to_appear < 0; ++f) {
    map.update(scene(true), kCamera);
    if (map.state({0.41, 0.01, 0.1}) == CellState::kOccupied) frames_to_appear = f + 1;
  }
  EXPECT_GE(frames_to_appear, 1);
  EXPECT_LE(frames_to_appear, 30);                                // under a second at 30 Hz
  for (int f = 0; f < 60; ++f) map.update(scene(true), kCamera);  // long enough to saturate

  int frames_to_clear = -1;
  for (int f = 0; f < 30 && frames_to_clear < 0; ++f) {
    map.update(scene(false), kCamera);
    if (map.state({0.41, 0.01, 0.1}) == CellState::kFree) frames_to_clear = f + 1;
  }
  EXPECT_GE(frames_to_clear, 1);
  EXPECT_LE(frames_to_clear, 30) << "removed box still in the map after 1 s";
}

TEST(OccupancyMap, RayBudgetIsRespected) {
  OccupancyMapParams p;
  p.max_rays_per_update = 100;
  p.clearing_phases = 1;
  OccupancyMap map(p);
  const OccupancyUpdateStats s = map.update(scene(false), kCamera);
  EXPECT_EQ(s.rays, 100);
  EXPECT_GT(s.endpoints, 1000);
  EXPECT_GT(s.free_cells, 0);
  EXPECT_FALSE(map.occupiedCells().empty());
}

TEST(OccupancyMap, IgnoresPointsBeyondMaxRange) {
  OccupancyMapParams p;
  p.max_range_m = 0.5;
  OccupancyMap map(p);
  map.update({{0.3f, 0.0f, 0.9f}, {2.0f, 0.0f, 0.0f}}, kCamera);
  EXPECT_EQ(map.state({0.3, 0.0, 0.9}), CellState::kOccupied);
  EXPECT_EQ(map.state({2.0, 0.0, 0.0}), CellState::kUnknown);
  map.clear();
  EXPECT_EQ(map.state({0.3, 0.0, 0.9}), CellState::kUnknown);
}

TEST(OccupancyMap, RejectsBadParameters) {
  OccupancyMapParams p;
  p.prob_miss = 0.6;
  try {
    OccupancyMap m(p);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "OccupancyMap: prob_miss must be in (0, 0.5), got 0.600000");
  }
  OccupancyMapParams q;
  q.resolution_m = 0.0;
  EXPECT_THROW(OccupancyMap{q}, std::invalid_argument);
}

}  // namespace
}  // namespace laserbt::perception
