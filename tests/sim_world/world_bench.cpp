// Benchmark (not a test): a 60 s fast-mode scenario on the reference world at 100 Hz world
// steps -- the user turns between buttons, table points and "look away" every 3 s, the arm
// gets velocity commands, the gripper closes and opens -- and, with --rendered, 6 s of
// rendered 640x480 frames grabbed at 30 Hz. Prints wall time (SteadyClock: benchmarks only).
#include <chrono>
#include <cstdio>
#include <cstring>

#include "drivers/sim/world/sim_world.h"
#include "world_fixture.h"

using namespace laserbt;
using namespace laserbt::drivers;
using namespace laserbt::drivers::sim::world;

int main(int argc, char** argv) {
  const bool rendered = argc > 1 && std::strcmp(argv[1], "--rendered") == 0;
  const WorldDescription w = testing::referenceWorld();
  SimWorldParams p = paramsFromWorld(w);
  p.arm = testing::gantryParams({0.05, 0.0, 0.5, 0.0, 0.0, 0.0});
  p.fast.dropout_probability = 0.05;
  if (rendered) p.mode = SpotMode::kRendered;
  SimWorld world(w, p, testing::gantryGeometry);
  std::vector<UserScriptStep> script;
  const char* buttons[] = {"x_plus", "y_minus", "z_plus", "open_gripper", "close_gripper"};
  for (int i = 0; i < 20; ++i) {
    const Timestamp at = fromSeconds(3.0 * i);
    if (i % 3 == 0) {
      script.push_back({at, UserTarget::onButton(buttons[i % 5])});
    } else if (i % 3 == 1) {
      script.push_back({at, UserTarget::toward({0.3 + 0.02 * i, -0.2 + 0.02 * i, 0.0})});
    } else {
      script.push_back({at, UserTarget::lookAway()});
    }
  }
  world.user().setScript(script);
  const int steps = rendered ? 600 : 6000;
  SteadyClock wall;
  const Timestamp t0 = wall.now();
  int frames = 0, spots = 0;
  std::uint64_t last = 0;
  for (int i = 0; i < steps; ++i) {
    if ((i / 200) % 2 == 0) {
      world.arm().commandVelocities(
          {{0.05, 0.02, 0.0, 0.1, 0.0, 0.0}, world.clock().now(), Duration{0}});
    }
    if (i % 1000 == 500) world.gripper().close(0.5);
    if (i % 1000 == 900) world.gripper().open();
    world.step(std::chrono::milliseconds(10));
    if (rendered) {
      if (world.camera().grab(Duration{0})) {
        ++frames;
        spots += world.camera().lastLabel().visible ? 1 : 0;
      }
      continue;
    }
    const SpotSample s = world.latestSpot();
    if (s.sequence != last) {
      last = s.sequence;
      ++frames;
      spots += s.visible ? 1 : 0;
    }
  }
  const double ms = toSeconds(wall.now() - t0) * 1e3;
  std::printf(
      "%s: %d steps = %.0f simulated s in %.1f ms wall (%.2f us/step); %d frames, %d "
      "with a spot\n",
      rendered ? "rendered" : "fast", steps, steps * 0.01, ms, 1e3 * ms / steps, frames, spots);
  return 0;
}
