#pragma once
// The daemon on the simulated world, in lockstep on simulated time: what `laserbt run` (no
// config), `laserbt demo`, `laserbt test-tree` and the scenario fixture run on.
//
// One SimSession owns a SimWorld (drivers/sim/world), the robot model that gives the world its
// kinematics, and a Daemon (apps/daemon) whose devices are the world's arm, gripper and camera.
// In fast spot mode the camera delivers frames without images and the frame processor turns
// the world's spot samples into observations through the perception smoother; in rendered mode
// frames are rendered and the perception pipeline (detector included) runs on them.
//
// advance(dt) runs, per control period: the world step, the daemon's camera step, a tree tick
// when a new observation arrived or the tree period elapsed, and the control step. The same
// options and seed give the same run, step for step.

#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <ostream>
#include <string>

#include "apps/daemon/daemon.h"
#include "core/clock.h"
#include "drivers/sim/world/sim_world.h"

namespace laserbt::apps::sim {

struct SimSessionOptions {
  /// World file; empty: trees/worlds/reference_world.xml of the source tree.
  std::filesystem::path world_file;
  /// Tree file; empty: trees/laser_interface.xml.
  std::filesystem::path tree_file;
  std::string main_tree;  ///< overrides the file's main_tree_to_execute
  /// Keyboard layout; empty: the world file's keyboard layout, else
  /// trees/keyboards/paper_keyboard.xml.
  std::filesystem::path keyboard_layout;
  drivers::sim::world::SpotMode spot_mode = drivers::sim::world::SpotMode::kFast;
  /// Rendered mode: the spot detector and the spot path's settings (a config's `<perception>`);
  /// none: the daemon's defaults. Fast mode has no detector (the spot comes from the laser ray
  /// with the detector's measured noise), so it does not use them.
  std::optional<std::string> detector;
  std::optional<perception::SpotPipelineParams> spot_path;
  std::uint64_t seed = 1;
  daemon::RateConfig rates;            ///< tree 50 Hz, control 250 Hz by default
  std::filesystem::path run_log;       ///< JSON-lines run log; empty: none
  /// Recording of the camera frames the daemon uses (`<record>`); none: not recorded.
  std::optional<daemon::RecordConfig> record;
  std::filesystem::path config_file;  ///< the config these options came from, for messages
  bool autostart = true;               ///< start ticking at once
  std::ostream* log_stream = nullptr;  ///< daemon log lines (null: kept in the API log only)
  /// Called after every control period (e.g. a scenario checking expectations).
  std::function<void()> on_step;
};

class SimSession {
 public:
  /// Throws what loading the world, tree, layout or model throws (messages name file and line).
  explicit SimSession(SimSessionOptions options);
  ~SimSession();
  SimSession(const SimSession&) = delete;
  SimSession& operator=(const SimSession&) = delete;

  /// Advances simulated time by `dt`, rounded up to whole control periods.
  void advance(Duration dt);
  /// Advances until `done()` holds (checked after each control period) or `timeout` elapsed.
  /// True when done() held.
  bool advanceUntil(const std::function<bool()>& done, Duration timeout);

  Timestamp now() const;
  Duration controlPeriod() const;
  drivers::sim::world::SimWorld& world();
  daemon::Daemon& daemon();
  const motion::RobotModel& robotModel() const;

  /// Runs on wall time instead: a thread steps the world in real time and the daemon runs its
  /// own threads on the world clock (their waits are wall waits, so only real time keeps their
  /// rates). Until stopRealtime(), advance() must not be called. Throws std::logic_error when
  /// already running in real time.
  void startRealtime();
  void stopRealtime();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Sets the joint names and limits of `info` (a simulated arm's) to the model's arm joints.
void setArmLimits(const motion::RobotModel& model, drivers::ArmInfo& info);

/// The source tree's folder holding the shipped trees (set at build time).
std::filesystem::path shippedTreesDirectory();

}  // namespace laserbt::apps::sim
