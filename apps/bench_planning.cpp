// `laserbt bench planning [--json]`: plan-and-go over the reference table.
//
// 200 seeded top-grasp targets over the workspace, each planned from the home pose, in the
// reference scene (table, user box) plus a 2 cm occupancy map with a few objects. The same
// queries are then planned with a plain configuration (FCL on the unpadded capsules and the
// octree, OMPL's default motion validation and simplification, no straight-line shortcut),
// and the ratio of the median times is printed. Times are wall time on one core (SteadyClock).

#include <octomap/OcTree.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <random>
#include <vector>

#include "apps/bench_stats.h"
#include "apps/benches.h"
#include "core/clock.h"
#include "motion/collision_world.h"
#include "motion/fcl_collision_checker.h"
#include "motion/planner.h"
#include "motion/reference_scene.h"

namespace laserbt::apps {
namespace {

using motion::JointVector;

/// A few objects on the table as 2 cm voxels: a bottle, a box, a mug, a block.
std::shared_ptr<octomap::OcTree> benchOccupancy() {
  auto tree = std::make_shared<octomap::OcTree>(0.02);
  auto fill = [&](auto inside, Eigen::Vector3d lo, Eigen::Vector3d hi) {
    for (double x = lo.x(); x <= hi.x(); x += 0.02)
      for (double y = lo.y(); y <= hi.y(); y += 0.02)
        for (double z = lo.z(); z <= hi.z(); z += 0.02)
          if (inside(x, y, z)) tree->updateNode(octomap::point3d(x, y, z), true);
  };
  const auto cylinder = [](double cx, double cy, double r) {
    return [=](double x, double y, double) { return std::hypot(x - cx, y - cy) <= r; };
  };
  const auto all = [](double, double, double) { return true; };
  fill(cylinder(0.45, 0.22, 0.04), {0.39, 0.16, 0.01}, {0.51, 0.28, 0.25});      // bottle
  fill(all, {0.58, -0.26, 0.01}, {0.68, -0.12, 0.11});                           // box
  fill(cylinder(0.30, -0.15, 0.045), {0.24, -0.21, 0.01}, {0.36, -0.09, 0.11});  // mug
  fill(all, {0.66, 0.05, 0.01}, {0.72, 0.11, 0.07});                             // block
  return tree;
}

struct RunFigures {
  int feasible = 0;
  int success = 0;
  int direct = 0;
  int colliding_when_rechecked = 0;
  std::vector<double> ms;
};

}  // namespace

int runPlanningBench(const BenchOptions& options) {
  motion::seedPlanningRandomness(4);
  const SteadyClock clock;
  const motion::RobotModel model = motion::RobotModel::reference();
  const auto tree = benchOccupancy();
  const auto boxes = motion::referenceSceneBoxes();

  motion::CollisionWorld world(model);
  for (const auto& b : boxes) world.addBox(b);
  world.setOccupancy(*tree);
  motion::FclCollisionChecker fcl(model);
  for (const auto& b : boxes) fcl.addBox(b);
  fcl.setOccupancy(tree);
  // dense re-check of every returned path, unpadded, at 1 mm
  motion::CollisionWorldParams exact;
  exact.robot_padding = 0.0;
  exact.octree_padding = 0.0;
  motion::CollisionWorld recheck(model, exact);
  for (const auto& b : boxes) recheck.addBox(b);
  recheck.setOccupancy(*tree);

  const JointVector home = motion::referenceHomeConfiguration(model);
  constexpr int kQueries = 200;
  std::mt19937_64 rng(20240613);
  const Eigen::AlignedBox3d ws = motion::referenceWorkspace();
  std::uniform_real_distribution<double> ux(ws.min().x(), ws.max().x());
  std::uniform_real_distribution<double> uy(ws.min().y(), ws.max().y());
  std::uniform_real_distribution<double> uz(0.02, ws.max().z());
  std::vector<Eigen::Vector3d> targets;
  for (int i = 0; i < kQueries; ++i) targets.emplace_back(ux(rng), uy(rng), uz(rng));

  auto run = [&](const motion::Planner& planner, const motion::CollisionChecker& checker,
                 std::uint64_t& checks) {
    RunFigures f;
    const std::uint64_t checks0 = checker.checkCount();
    for (const auto& p : targets) {
      const Timestamp t0 = clock.now();
      const motion::PlanResult r = planner.plan(home, motion::PlanTarget::topGrasp(p));
      const double ms = toSeconds(clock.now() - t0) * 1e3;
      const bool refused = r.status == motion::PlanStatus::kGoalInCollision ||
                           r.status == motion::PlanStatus::kGoalOutOfReach ||
                           r.status == motion::PlanStatus::kGoalJointLimits;
      if (refused) continue;
      ++f.feasible;
      f.ms.push_back(ms);
      if (r.status != motion::PlanStatus::kSuccess) continue;
      ++f.success;
      f.direct += r.direct;
      const auto& t = r.trajectory;
      for (double time = 0.0; time <= t.duration(); time += 1e-3) {
        if (recheck.inCollision(t.sample(time).position)) {
          ++f.colliding_when_rechecked;
          break;
        }
      }
    }
    checks = checker.checkCount() - checks0;
    return f;
  };

  motion::PlannerParams fast_params;
  fast_params.timeout = 1.0;
  const motion::Planner fast(model, world, fast_params, &clock);
  std::uint64_t fast_checks = 0;
  const RunFigures a = run(fast, world, fast_checks);

  motion::PlannerParams plain_params;
  plain_params.try_direct_path = false;
  plain_params.ompl_default_segment_fraction = 0.01;  // OMPL's default resolution
  plain_params.max_goal_configurations = 1;
  plain_params.timeout = 2.0;
  plain_params.max_collision_checks = 100000000;
  const motion::Planner plain(model, fcl, plain_params, &clock);
  std::uint64_t plain_checks = 0;
  const RunFigures b = run(plain, fcl, plain_checks);

  // Raw collision-check throughput on random configurations.
  auto throughput = [&](const motion::CollisionChecker& checker, int n) {
    std::mt19937_64 qrng(5);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    std::vector<JointVector> qs(static_cast<std::size_t>(n));
    for (auto& q : qs) {
      for (int i = 0; i < motion::kArmDof; ++i) {
        q[i] =
            model.lowerLimits()[i] + unit(qrng) * (model.upperLimits()[i] - model.lowerLimits()[i]);
      }
    }
    int hits = 0;
    const Timestamp t0 = clock.now();
    for (const auto& q : qs) hits += checker.inCollision(q);
    const double s = toSeconds(clock.now() - t0);
    (void)hits;
    return n / s;
  };
  const double checks_per_s = throughput(world, 200000);
  const double plain_checks_per_s = throughput(fcl, 20000);

  const double success_rate = a.feasible ? static_cast<double>(a.success) / a.feasible : 0.0;
  const double plain_success_rate = b.feasible ? static_cast<double>(b.success) / b.feasible : 0.0;
  const double median = percentile(a.ms, 0.5), p95 = percentile(a.ms, 0.95);
  const double max = a.ms.empty() ? 0.0 : *std::max_element(a.ms.begin(), a.ms.end());
  const double plain_median = percentile(b.ms, 0.5);
  const double ratio = median > 0.0 ? plain_median / median : 0.0;

  std::printf("planning bench: %d top-grasp targets over the table, reference scene + %zu voxels\n",
              kQueries, world.voxelCount());
  std::printf(
      "  fast  : feasible %d, success_rate %.3f (%d direct), median %.3f ms, p95 %.3f ms, "
      "max %.3f ms, paths colliding on 1 mm re-check %d\n",
      a.feasible, success_rate, a.direct, median, p95, max, a.colliding_when_rechecked);
  std::printf("          %.0f collision checks/s (random configurations), %.0f checks per query\n",
              checks_per_s, a.feasible ? static_cast<double>(fast_checks) / a.feasible : 0.0);
  std::printf(
      "  plain : feasible %d, success_rate %.3f, median %.3f ms, p95 %.3f ms, "
      "%.0f FCL checks/s, paths colliding on 1 mm re-check %d\n",
      b.feasible, plain_success_rate, plain_median, percentile(b.ms, 0.95), plain_checks_per_s,
      b.colliding_when_rechecked);
  std::printf("  plain / fast median ratio: %.1f\n", ratio);
  if (options.json) {
    const nlohmann::json j = {
        {"queries", kQueries},
        {"feasible", a.feasible},
        {"success_rate", success_rate},
        {"median_ms", median},
        {"p95_ms", p95},
        {"max_ms", max},
        {"collision_checks_per_s", checks_per_s},
        {"direct_paths", a.direct},
        {"paths_colliding_on_recheck", a.colliding_when_rechecked},
        {"plain_success_rate", plain_success_rate},
        {"plain_median_ms", plain_median},
        {"plain_p95_ms", percentile(b.ms, 0.95)},
        {"plain_collision_checks_per_s", plain_checks_per_s},
        {"plain_paths_colliding_on_recheck", b.colliding_when_rechecked},
        {"plain_to_fast_median_ratio", ratio},
    };
    std::cout << j.dump() << std::endl;
  }
  return 0;
}

}  // namespace laserbt::apps
