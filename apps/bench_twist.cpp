// `laserbt bench twist [--json]`: cost of one twist-controller step (differential IK, limits,
// singularity and collision scaling) in the reference scene with an occupancy map, on a
// simulated arm jogging in changing directions. Wall time on one core (SteadyClock).

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>
#include <iostream>
#include <vector>

#include "apps/benches.h"
#include "core/clock.h"
#include "motion/collision_world.h"
#include "motion/reference_scene.h"
#include "motion/twist_controller.h"

namespace laserbt::apps {

int runTwistBench(const BenchOptions& options) {
  const SteadyClock wall;
  const motion::RobotModel model = motion::RobotModel::reference();
  motion::CollisionWorld world(model);
  for (const auto& b : motion::referenceSceneBoxes()) world.addBox(b);
  std::vector<Eigen::AlignedBox3d> voxels;  // a block of 2 cm voxels on the table
  for (double x = 0.5; x < 0.6; x += 0.02)
    for (double y = -0.1; y < 0.0; y += 0.02)
      for (double z = 0.0; z < 0.1; z += 0.02)
        voxels.emplace_back(Eigen::Vector3d(x, y, z),
                            Eigen::Vector3d(x + 0.02, y + 0.02, z + 0.02));
  world.setOccupiedVoxels(voxels);

  motion::TwistController controller(model, &world);
  ManualClock sim;  // the controller runs on simulated time; only the bench reads wall time
  const double period = 0.002;
  motion::JointVector q = motion::referenceHomeConfiguration(model);
  const Eigen::Vector3d directions[] = {{1, 0, 0},  {0, 1, 0}, {-1, 0, 0},    {0, -1, 0},
                                        {0, 0, -1}, {0, 0, 1}, {0.7, 0.7, 0}, {-0.7, -0.7, 0}};
  constexpr int kSteps = 40000;
  std::vector<double> us;
  us.reserve(kSteps);
  std::uint32_t limited = 0;
  for (int k = 0; k < kSteps; ++k) {
    sim.advance(fromSeconds(period));
    if (k % 10 == 0) {
      motion::TwistCommand cmd;
      cmd.linear = 0.025 * directions[(k / 1500) % 8];
      cmd.angular = Eigen::Vector3d(0, 0, (k / 3000) % 2 ? 0.25 : -0.25);
      cmd.stamp = sim.now();
      controller.setCommand(cmd);
    }
    const Timestamp t0 = wall.now();
    const motion::TwistStepResult r = controller.step(sim.now(), q);
    us.push_back(toSeconds(wall.now() - t0) * 1e6);
    limited += r.limits != motion::kTwistNone;
    q += r.velocity * period;
  }
  std::vector<double> sorted = us;
  std::sort(sorted.begin(), sorted.end());
  double total = 0.0;
  for (double v : us) total += v;
  const double mean = total / kSteps;
  const double p99 = sorted[static_cast<std::size_t>(0.99 * (kSteps - 1))];
  const double max = sorted.back();
  const double rate = 1e6 / mean;
  std::printf(
      "twist bench: %d steps, us_per_step %.2f (median %.2f, p99 %.2f, max %.2f), "
      "achievable rate %.0f Hz, %u steps limited\n",
      kSteps, mean, sorted[kSteps / 2], p99, max, rate, limited);
  if (options.json) {
    const nlohmann::json j = {
        {"steps", kSteps}, {"us_per_step", mean}, {"median_us", sorted[kSteps / 2]},
        {"p99_us", p99},   {"max_us", max},       {"rate_hz", rate}};
    std::cout << j.dump() << std::endl;
  }
  return 0;
}

}  // namespace laserbt::apps
