#pragma once
// The runtime daemon: owns the devices and three loops — the camera thread (frames ->
// observations), the tree thread (ticks the behaviour tree at a fixed rate on the newest
// observation) and the control thread (forwards the tree's velocity command to the arm while it
// is fresh, stops the arm when it is not, supervises faults). It hot-reloads the tree and the
// keyboard layout when their files change, and is driven by the control API (control_server.h).
//
// Every loop is a public step function. The threads started by startThreads() call them at their
// rates on the daemon's Clock; tests call them directly on a ManualClock, deterministically.
// All public member functions may be called from any thread.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "apps/daemon/config.h"
#include "apps/daemon/devices.h"
#include "apps/daemon/frame_processor.h"
#include "apps/daemon/logger.h"
#include "bt_nodes/laser/robot_context.h"
#include "bt_nodes/node_registry.h"
#include "bt_nodes/status.h"
#include "core/clock.h"
#include "drivers/types.h"
#include "motion/collision_world.h"
#include "motion/motion_config.h"
#include "motion/robot_model.h"
#include "perception/spot_observation.h"

namespace laserbt::daemon {

/// What a tree's domain nodes may use of the daemon (bt_nodes/laser/robot_context.h).
using RobotContext = laser::RobotContext;

/// The robot as the motion layer sees it: model, tunables, static obstacles, named poses.
struct RobotSetup {
  motion::RobotModel model = motion::RobotModel::reference();
  motion::MotionConfig motion;
  std::vector<motion::CollisionBox> boxes;                 ///< static obstacles [base_link]
  std::map<std::string, motion::JointVector> named_poses;  ///< e.g. "home" [rad]
};
/// `model` on the reference table (motion/reference_scene.h), "home" its ready pose above the
/// table middle. When the model cannot reach that pose there is no "home": `why_no_home` (if
/// given) gets the reason.
RobotSetup robotSetupOnReferenceTable(motion::RobotModel model, std::string* why_no_home = nullptr);
/// The reference arm on the reference table.
RobotSetup referenceRobotSetup();

enum class DaemonMode {
  kIdle,      ///< tree loaded, not ticking
  kRunning,   ///< tree ticking
  kFaulted,   ///< a fault stopped the arm and halted the tree; POST /start or /reset clears it
  kEStopped,  ///< emergency stop: arm stopped, start refused until reset()
};
/// "idle", "running", "faulted", "estopped".
const char* toString(DaemonMode mode);

/// One fault or error the daemon reported.
struct FaultRecord {
  Timestamp time{0};    ///< on the daemon's Clock [ns]
  std::string kind;     ///< "node", "arm", "camera", "command", "reload", "estop"
  std::string node;     ///< path of the failing node (kind "node"), else empty
  std::string message;  ///< for the person
};

struct NodeStatusInfo {
  std::string path;  ///< e.g. "MainTree/Sequence/Sleep"
  std::string id;    ///< registration ID, e.g. "Sleep"
  bt::NodeStatus status = bt::NodeStatus::Idle;
};

/// A snapshot for GET /status.
struct DaemonStatus {
  DaemonMode mode = DaemonMode::kIdle;
  std::string tree_id;              ///< the running main tree's ID
  std::filesystem::path tree_file;  ///< watched file (empty when loaded from text)
  bt::NodeStatus tree_status = bt::NodeStatus::Idle;
  std::optional<bt::NodeStatus> last_result;  ///< how the last run of the tree ended
  std::uint64_t ticks = 0;                    ///< tree ticks since start
  std::vector<NodeStatusInfo> nodes;          ///< parents before children
  perception::SpotObservation observation;    ///< newest observation
  std::uint64_t frames = 0;                   ///< new frames received
  /// Frames with a new sequence number that were still not new: the last new frame's picture
  /// again, or a stamp ahead of the daemon's clock (apps/daemon/README.md).
  std::uint64_t rejected_frames = 0;
  std::optional<Duration> frame_age;  ///< now - arrival of the newest frame (none yet: empty)
  drivers::JointState joints;         ///< newest arm state (control loop)
  std::string arm_activity;           ///< drivers::toString(ArmActivity)
  std::string arm_fault;              ///< empty when healthy
  std::optional<drivers::GripperState> gripper;  ///< empty without a gripper
  std::optional<std::vector<double>> command;    ///< active joint velocity command [rad/s]
  std::vector<FaultRecord> errors;               ///< most recent last (at most 20)
  bool last_reload_ok = true;
  std::vector<std::string> last_reload_diagnostics;  ///< "FILE:LINE: error: ..." lines
  std::uint64_t layout_version = 0;                  ///< increments on every accepted layout reload
  std::string active;  ///< name (or ID) of the running action node, empty when none
  /// Frame-to-command latency: from the acquisition stamp of the newest frame to the moment a
  /// command started or stopped because of it (daemon clock) [ms].
  struct Latency {
    std::uint64_t samples = 0;
    double last_ms = 0.0;
    double mean_ms = 0.0;
    double max_ms = 0.0;
  } latency;
  /// `<record>`: where the camera frames go, how many were written and dropped, and the error
  /// that ended the recording (empty while it runs); none without `<record>`.
  struct Recording {
    std::filesystem::path dir;
    std::uint64_t frames = 0;
    std::uint64_t dropped = 0;
    bool limit_reached = false;  ///< it took `max_frames` and ended there
    std::string error;
  };
  std::optional<Recording> recording;
};

/// Outcome of a control command (start, stop, load a tree, ...).
struct ActionResult {
  bool ok = true;
  std::string message;
  std::vector<std::string> diagnostics;  ///< validation diagnostics when a tree was refused
};

struct DaemonOptions {
  std::ostream* log_stream = nullptr;  ///< human log lines also go here (stderr in production)
  LoggerParams logger;
  /// Folders trees may <include> from, besides the tree file's own folder.
  std::vector<std::filesystem::path> include_roots;
  /// Turns frames into observations; null: StampOnlyProcessor.
  std::unique_ptr<FrameProcessor> processor;
  /// The robot for the motion nodes and the twist control loop; empty: referenceRobotSetup().
  std::optional<RobotSetup> robot;
};

class Daemon {
 public:
  using RegistryFactory = std::function<bt::NodeRegistry(RobotContext&)>;

  /// Loads the configured tree (and layout) on `clock` (which must outlive the daemon) and opens
  /// the run log. Throws bt::LoadError for an invalid tree, std::runtime_error for an invalid
  /// layout or a run log that cannot be opened, std::invalid_argument for missing devices.
  /// Starts idle unless config.autostart.
  Daemon(DaemonConfig config, DeviceSet devices, const Clock& clock, RegistryFactory make_registry,
         DaemonOptions options = {});
  /// Stops the threads and the arm.
  ~Daemon();
  Daemon(const Daemon&) = delete;
  Daemon& operator=(const Daemon&) = delete;

  // ---- the loops, one step each ----
  /// Grabs the newest frame (if any), processes it, publishes the observation. True when a new
  /// observation was published (the tree thread then ticks at once, not at its next period).
  /// `wait`: how long grab() may block for a frame.
  bool stepCamera(Duration wait = Duration::zero());
  /// Polls the watched files (every reload_poll), then ticks the tree once when running.
  void stepTree();
  /// Supervises faults (arm, camera timeout), forwards or stops the velocity command, samples the
  /// devices' state and writes the run log.
  void stepControl();

  /// Runs the three loops on their own threads at the configured rates (camera: twice its
  /// nominal frame rate). Idempotent.
  void startThreads();
  /// Stops and joins the threads (the arm is not stopped). Idempotent.
  void stopThreads();
  /// Clean shutdown: halts the tree, stops the arm, stops the threads, flushes the run log.
  void shutdown();

  // ---- control commands ----
  ActionResult start();  ///< start ticking; refused when e-stopped or the arm fault persists
  ActionResult stop();   ///< halt the tree and stop the arm now
  ActionResult halt();   ///< halt the tree; the arm stops when the control loop sees no command
  ActionResult estop();  ///< stop the arm at once, halt the tree, refuse start until reset()
  ActionResult reset();  ///< clear e-stop and faults (clears device faults)
  /// Validates, then swaps in the tree at a safe point (old tree halted, arm stopped); the mode
  /// is kept. Invalid: ok = false with the diagnostics, the old tree keeps running untouched.
  /// A file becomes the watched tree file; text stops the watching.
  ActionResult loadTreeFile(const std::filesystem::path& file);
  ActionResult loadTreeText(const std::string& xml, const std::string& name = "<api>");

  DaemonStatus status() const;
  Logger& logger();
  RobotContext& context();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace laserbt::daemon
