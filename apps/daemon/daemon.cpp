#include "apps/daemon/daemon.h"

#include <tinyxml2.h>
#include <nlohmann/json.hpp>

#include <Eigen/Geometry>

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <fstream>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <system_error>
#include <thread>
#include <utility>

#include "apps/daemon/frame_recorder.h"
#include "bt_nodes/tree.h"
#include "bt_nodes/xml_loader.h"
#include "motion/reference_scene.h"
#include "motion/twist_controller.h"
#include "perception/exposure_check.h"

namespace laserbt::daemon {

const char* toString(DaemonMode mode) {
  switch (mode) {
    case DaemonMode::kIdle:
      return "idle";
    case DaemonMode::kRunning:
      return "running";
    case DaemonMode::kFaulted:
      return "faulted";
    case DaemonMode::kEStopped:
      return "estopped";
  }
  return "unknown";
}

namespace {

constexpr std::size_t kMaxErrors = 20;

// Why a frame with a new sequence number is still not new (Daemon::Impl::rejectedFrame): the
// camera fault's message ends with one of these.
constexpr const char* kRejectedAhead = "the camera stamps its frames ahead of the daemon's clock";
constexpr const char* kRejectedLate =
    "the camera's frames arrive later than camera_timeout_s after their stamps";
constexpr const char* kRejectedRepeat = "the camera re-sends one picture under new frame numbers";

std::string seconds(Duration d) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3f s", toSeconds(d));
  return buf;
}

/// A file watched for changes by modification time and size.
struct WatchedFile {
  std::filesystem::path path;
  std::filesystem::file_time_type mtime{};
  std::uintmax_t size = 0;

  void remember() {
    std::error_code ec;
    mtime = std::filesystem::last_write_time(path, ec);
    size = std::filesystem::file_size(path, ec);
  }
  /// True when the file changed since remember() (a missing file counts as unchanged: an editor
  /// saving by rename makes it vanish for a moment).
  bool changed() const {
    if (path.empty()) return false;
    std::error_code ec;
    const auto t = std::filesystem::last_write_time(path, ec);
    if (ec) return false;
    const auto s = std::filesystem::file_size(path, ec);
    if (ec) return false;
    return t != mtime || s != size;
  }
};

/// Loads a keyboard layout; on failure `problems` gets the "FILE:LINE: error: ..." line.
std::shared_ptr<const perception::KeyboardLayout> loadLayout(const std::filesystem::path& file,
                                                             std::vector<std::string>& problems) {
  try {
    return std::make_shared<const perception::KeyboardLayout>(
        perception::loadKeyboardLayout(file.string()));
  } catch (const std::exception& e) {
    problems.push_back(e.what());
    return nullptr;
  }
}

/// The deepest RUNNING action node: what the robot is doing now, for logs and plots.
std::string activeAction(const bt::Tree& tree) {
  const bt::TreeNode* found = nullptr;
  for (const bt::TreeNode* n : tree.nodes()) {
    if (n->kind() == bt::NodeKind::Action && n->status() == bt::NodeStatus::Running) found = n;
  }
  if (!found) return {};
  return found->name().empty() ? found->registrationId() : found->name();
}

std::vector<std::string> diagnosticLines(const bt::ValidationReport& report) {
  std::vector<std::string> out;
  for (const auto& d : report.diagnostics) out.push_back(d.toString());
  return out;
}

}  // namespace

RobotSetup robotSetupOnReferenceTable(motion::RobotModel model, std::string* why_no_home) {
  RobotSetup setup{std::move(model), {}, motion::referenceSceneBoxes(), {}};
  try {
    setup.named_poses["home"] = motion::referenceHomeConfiguration(setup.model);
  } catch (const std::runtime_error& e) {
    if (why_no_home) *why_no_home = e.what();
  }
  return setup;
}

RobotSetup referenceRobotSetup() {
  return robotSetupOnReferenceTable(motion::RobotModel::reference());
}

struct Daemon::Impl final : RobotContext {
  Impl(DaemonConfig cfg, DeviceSet dev, const Clock& c, DaemonOptions opts)
      : config(std::move(cfg)),
        devices(std::move(dev)),
        clock_(c),
        options(std::move(opts)),
        log(c, options.log_stream, options.logger) {
    if (!devices.camera) throw std::invalid_argument("the daemon needs a camera (none given)");
    if (!devices.arm) throw std::invalid_argument("the daemon needs an arm (none given)");
    if (!options.processor) options.processor = std::make_unique<StampOnlyProcessor>();
    if (!options.robot) options.robot = referenceRobotSetup();
    arm_info = devices.arm->info();
    if (static_cast<int>(arm_info.joint_names.size()) != motion::kArmDof) {
      throw std::invalid_argument(
          "the arm '" + arm_info.name + "' has " + std::to_string(arm_info.joint_names.size()) +
          " joints; the robot model has " + std::to_string(motion::kArmDof));
    }
    twist_world = makeCollisionWorld();
    twist = std::make_unique<motion::TwistController>(robot().model, twist_world.get(),
                                                      robot().motion.twist);
  }

  const RobotSetup& robot() const { return *options.robot; }

  // ---- RobotContext ----
  perception::SpotObservation latestObservation() const override {
    std::lock_guard lock(obs_mutex);
    return observation;
  }
  void commandJointVelocity(const std::vector<double>& velocity) override {
    std::lock_guard lock(state_mutex);
    if (!have_command || command_kind != CommandKind::kJointVelocity) noteLatencyLocked();
    command_velocity = velocity;
    command_kind = CommandKind::kJointVelocity;
    command_stamp = clock_.now();
    have_command = true;
  }

  /// A command started or stopped: how long after the acquisition of the frame that caused it
  /// (the newest one). Each frame counts once. Caller holds state_mutex.
  void noteLatencyLocked() {
    perception::SpotObservation obs;
    {
      std::lock_guard lock(obs_mutex);
      obs = observation;
    }
    if (obs.sequence == 0 || obs.sequence == latency_sequence) return;
    latency_sequence = obs.sequence;
    const double ms = toSeconds(clock_.now() - obs.stamp) * 1e3;
    DaemonStatus::Latency& l = latency;
    ++l.samples;
    l.last_ms = ms;
    l.mean_ms += (ms - l.mean_ms) / static_cast<double>(l.samples);
    l.max_ms = std::max(l.max_ms, ms);
  }
  void commandTwist(const motion::TwistCommand& command) override {
    std::lock_guard lock(state_mutex);
    if (!have_command || command_kind != CommandKind::kTwist) noteLatencyLocked();
    twist_command = command;
    command_kind = CommandKind::kTwist;
    command_stamp = clock_.now();
    have_command = true;
  }
  /// Stops the arm here, on the caller's thread, rather than at the next control step: a node
  /// that clears its jog and then sends a trajectory must not have the trajectory stopped by a
  /// late stop of the jog.
  void clearCommand() override {
    std::lock_guard lock(state_mutex);
    if (have_command) noteLatencyLocked();
    have_command = false;
    if (commanding) {
      commanding = false;
      twist_active = false;
      devices.arm->stop();
    }
  }
  std::shared_ptr<const perception::KeyboardLayout> keyboardLayout() const override {
    std::lock_guard lock(obs_mutex);
    return layout;
  }
  const motion::RobotModel& robotModel() const override { return robot().model; }
  const motion::MotionConfig& motionConfig() const override { return robot().motion; }
  std::unique_ptr<motion::CollisionWorld> makeCollisionWorld() const override {
    auto world = std::make_unique<motion::CollisionWorld>(robot().model, robot().motion.collision);
    for (const motion::CollisionBox& box : robot().boxes) world->addBox(box);
    return world;
  }
  std::optional<motion::JointVector> namedPose(const std::string& name) const override {
    const auto it = robot().named_poses.find(name);
    if (it == robot().named_poses.end()) return std::nullopt;
    return it->second;
  }
  std::vector<std::string> namedPoseNames() const override {
    std::vector<std::string> names;
    for (const auto& [name, q] : robot().named_poses) names.push_back(name);
    return names;
  }
  double speedScale() const override { return speed_scale.load(); }
  void setSpeedScale(double scale) override {
    if (!(scale > 0.0 && scale <= 1.0)) {
      throw std::invalid_argument("speed scale " + std::to_string(scale) + " is not in (0, 1]");
    }
    speed_scale.store(scale);
  }
  void announceTarget(const std::optional<Eigen::Vector3d>& p_BaseTarget) override {
    std::lock_guard lock(state_mutex);
    target = p_BaseTarget;
  }
  void reportFailure(const std::string& kind, const std::string& node_path,
                     const std::string& message) override {
    std::lock_guard lock(state_mutex);
    have_command = false;
    if (commanding) {
      commanding = false;
      devices.arm->stop();
    }
    recordErrorLocked(kind, node_path, message);
    log.error(kind + " failure in " + node_path + ": " + message);
    if (devices.feedback) devices.feedback->beep(drivers::BeepKind::kError);
  }
  drivers::Arm& arm() override { return *devices.arm; }
  drivers::Gripper* gripper() override { return devices.gripper.get(); }
  drivers::Feedback* feedback() override { return devices.feedback.get(); }
  const Clock& clock() const override { return clock_; }

  // ---- helpers; names say which lock the caller holds ----

  /// Caller holds state_mutex. Stops the arm, drops the command, records and logs the fault.
  void enterFaultLocked(const std::string& kind, const std::string& node,
                        const std::string& message) {
    devices.arm->stop();
    have_command = false;
    commanding = false;
    if (mode != DaemonMode::kEStopped) mode = DaemonMode::kFaulted;
    halt_requested = true;
    recordErrorLocked(kind, node, message);
    log.error(kind + " fault: " + message + (node.empty() ? "" : " (node " + node + ")") +
              "; arm stopped, tree halted");
    if (devices.feedback) devices.feedback->beep(drivers::BeepKind::kError);
  }

  void recordErrorLocked(const std::string& kind, const std::string& node,
                         const std::string& message) {
    errors.push_back({clock_.now(), kind, node, message});
    while (errors.size() > kMaxErrors) errors.pop_front();
  }

  /// Camera thread. Why `frame`, under a new sequence number, is still not a new frame, or
  /// null when it is one (one of the kRejected... reasons, compared by address):
  ///  - its stamp lies more than perception::kMaxStampLead ahead of the daemon's clock: the
  ///    driver stamps with another clock, and such a stamp would keep the last spot "fresh"
  ///    after the camera froze, for as long as the lead;
  ///  - it arrives more than camera_timeout after its stamp: a driver on a clock that lags, or
  ///    a stalled queue. Its spot would be stale on arrival, so the arm would never move and
  ///    nobody would know why; as "no frame", the watchdog says so;
  ///  - it carries the very colour picture of the last new frame: a driver re-queuing its last
  ///    buffer with fresh numbers. No sensor gives two byte-identical pictures in a row (its
  ///    noise differs in nearly every pixel), and a covered lens that gives flat black is as
  ///    blind. The comparison stops at the first differing byte, so a live camera costs one
  ///    copy per frame (0.02 ms at 640x480). Frames without a picture (fast simulation) are
  ///    not compared.
  /// Either way the observation goes stale and the camera watchdog faults as for a frozen
  /// camera, its message saying why (`rejecting`); the first frame of each episode is logged.
  const char* rejectedFrame(const drivers::RgbdFrame& frame, Timestamp now) {
    const char* reason = nullptr;
    std::string detail;
    const std::vector<std::uint8_t>& picture = frame.color.bgr;
    if (perception::stampAhead(frame.stamp, now)) {
      reason = kRejectedAhead;
      detail = "stamped frame " + std::to_string(frame.sequence) + " " +
               seconds(frame.stamp - now) +
               " ahead of the daemon's clock; frames are not new until their stamps are on it "
               "(a driver stamping with its own clock?)";
    } else if (now - frame.stamp > config.rates.camera_timeout) {
      reason = kRejectedLate;
      detail = "delivered frame " + std::to_string(frame.sequence) + " " +
               seconds(now - frame.stamp) + " after its stamp (camera_timeout_s " +
               seconds(config.rates.camera_timeout) +
               "); frames are not new until they arrive in time (a driver stamping with a "
               "lagging clock, or a stalled queue?)";
    } else if (!picture.empty() && picture == last_picture) {
      reason = kRejectedRepeat;
      detail = "sent the picture of frame " + std::to_string(last_picture_sequence) +
               " again as frame " + std::to_string(frame.sequence) +
               "; frames are not new until the picture changes (frozen driver or covered lens)";
    } else {
      last_picture.assign(picture.begin(), picture.end());
      last_picture_sequence = frame.sequence;
    }
    const char* before = nullptr;
    {
      std::lock_guard lock(obs_mutex);
      if (reason != nullptr) ++rejected_frames;
      before = std::exchange(rejecting, reason);
    }
    if (reason != nullptr && reason != before) {
      log.warn("camera '" + devices.camera->info().name + "' " + detail);
    } else if (reason == nullptr && before != nullptr) {
      log.info("camera frames are new again from frame " + std::to_string(frame.sequence));
    }
    return reason;
  }

  /// Caller holds tree_mutex.
  void haltTreeLocked() {
    if (tree) tree->haltTree();
  }

  /// The config's main_tree applies to the configured tree file only; other trees run the
  /// tree they name themselves.
  bt::LoadOptions loadOptions(const std::filesystem::path& file = {}) const {
    bt::LoadOptions o;
    o.include_roots = options.include_roots;
    if (!file.empty() && file == config.tree_file) o.main_tree = config.main_tree;
    return o;
  }

  /// Swaps `next` in at a safe point. Caller holds tree_mutex (between ticks).
  void swapTreeLocked(std::unique_ptr<bt::Tree> next, const std::string& source) {
    haltTreeLocked();
    {
      std::lock_guard lock(state_mutex);
      have_command = false;
      commanding = false;
      devices.arm->stop();
      last_reload_ok = true;
      last_reload_diagnostics.clear();
    }
    tree = std::move(next);
    log.info("tree '" + tree->mainTreeId() + "' loaded from " + source);
  }

  /// Validates and builds; on failure records and logs the diagnostics and returns null.
  std::unique_ptr<bt::Tree> buildTree(const std::function<bt::ValidationReport()>& validate,
                                      const std::function<bt::Tree()>& build,
                                      const std::string& source, ActionResult& result) {
    bt::ValidationReport report = validate();
    if (report.ok()) {
      try {
        return std::make_unique<bt::Tree>(build());
      } catch (const bt::LoadError& e) {
        report = e.report();
      } catch (const std::exception& e) {
        report.diagnostics.push_back({bt::Diagnostic::Severity::Error, source, 0, e.what()});
      }
    }
    result.ok = false;
    result.diagnostics = diagnosticLines(report);
    if (result.diagnostics.empty()) result.diagnostics.push_back(source + ": error: not loadable");
    result.message = "tree from " + source + " is invalid; the old tree is kept";
    std::lock_guard lock(state_mutex);
    last_reload_ok = false;
    last_reload_diagnostics = result.diagnostics;
    recordErrorLocked("reload", "", result.message + ": " + result.diagnostics.front());
    log.error(result.message);
    for (const auto& line : result.diagnostics) log.error("  " + line);
    return nullptr;
  }

  /// Watches the tree file and every file it includes (as read by the last validation).
  void watchTreeFiles(const std::filesystem::path& file, const std::vector<std::string>& read) {
    tree_watch.path = file;
    tree_watch.remember();  // an invalid file is not retried until it changes again
    include_watches.clear();
    for (const std::string& f : read) {
      if (f == file.lexically_normal().string() || !std::filesystem::exists(f)) continue;
      include_watches.push_back(WatchedFile{f});
      include_watches.back().remember();
    }
  }

  ActionResult loadFileLocked(const std::filesystem::path& file) {
    ActionResult result;
    bt::XmlLoader loader(*registry, loadOptions(file));
    std::vector<std::string> read;
    auto next = buildTree(
        [&] {
          bt::ValidationReport report = loader.validateFile(file);
          read = report.files;
          return report;
        },
        [&] { return loader.buildFromFile(file, clock_); }, file.string(), result);
    watchTreeFiles(file, read);
    if (!next) return result;
    swapTreeLocked(std::move(next), file.string());
    result.message = "tree '" + tree->mainTreeId() + "' loaded";
    return result;
  }

  void pollFilesLocked() {
    const Timestamp now = clock_.now();
    if (now < next_poll) return;
    next_poll = now + config.rates.reload_poll;
    const auto include_changed = std::find_if(include_watches.begin(), include_watches.end(),
                                              [](const WatchedFile& w) { return w.changed(); });
    if (tree_watch.changed()) {
      log.info("tree file " + tree_watch.path.string() + " changed; reloading");
      loadFileLocked(tree_watch.path);
    } else if (include_changed != include_watches.end()) {
      log.info("included file " + include_changed->path.string() + " changed; reloading " +
               tree_watch.path.string());
      loadFileLocked(tree_watch.path);
    }
    if (layout_watch.changed()) {
      layout_watch.remember();
      std::vector<std::string> problems;
      auto next = loadLayout(layout_watch.path, problems);
      if (next) {
        std::lock_guard lock(obs_mutex);
        layout = std::move(next);
      }
      std::lock_guard lock(state_mutex);
      if (problems.empty()) {
        ++layout_version;
        log.info("keyboard layout " + layout_watch.path.string() + " reloaded");
      } else {
        last_reload_ok = false;
        last_reload_diagnostics = problems;
        recordErrorLocked("reload", "",
                          "keyboard layout is invalid; the old one is kept: " + problems.front());
        log.error("keyboard layout " + layout_watch.path.string() +
                  " is invalid; the old one is kept");
        for (const auto& line : problems) log.error("  " + line);
      }
    }
  }

  void writeRunLog(Timestamp now) {
    if (!run_log.is_open() || now < next_run_log) return;
    next_run_log = now + config.rates.run_log_period;
    nlohmann::json line;
    line["t_s"] = toSeconds(now);
    const perception::SpotObservation obs = latestObservation();
    line["frame"] = {{"sequence", obs.sequence},
                     {"stamp_ns", obs.stamp.count()},
                     {"retractions", obs.retractions}};
    if (obs.present) {
      line["spot"] = {{"pixel", {obs.pixel.x(), obs.pixel.y()}},
                      {"point", {obs.point.x(), obs.point.y(), obs.point.z()}},
                      {"confidence", obs.confidence}};
    } else {
      line["spot"] = nullptr;
    }
    line["joints"] = {{"position", joint_sample.position}, {"velocity", joint_sample.velocity}};
    if (joint_sample.position.size() == static_cast<std::size_t>(motion::kArmDof) &&
        joint_sample.velocity.size() == static_cast<std::size_t>(motion::kArmDof)) {
      const motion::JointVector q =
          Eigen::Map<const motion::JointVector>(joint_sample.position.data());
      const motion::JointVector qd =
          Eigen::Map<const motion::JointVector>(joint_sample.velocity.data());
      Eigen::Isometry3d X_BaseTool;
      motion::Jacobian J;
      robot().model.toolPoseAndJacobian(q, X_BaseTool, J);
      const Eigen::Vector3d p = X_BaseTool.translation();
      const Eigen::Vector3d ypr = X_BaseTool.rotation().eulerAngles(2, 1, 0);
      const Eigen::Matrix<double, 6, 1> v = J * qd;
      line["tool"] = {{"position", {p.x(), p.y(), p.z()}},
                      {"rpy", {ypr[2], ypr[1], ypr[0]}},
                      {"linear_velocity", {v[0], v[1], v[2]}},
                      {"angular_velocity", {v[3], v[4], v[5]}}};
    } else {
      line["tool"] = nullptr;
    }
    if (gripper_sample) {
      line["gripper"] = {{"position", gripper_sample->position},
                         {"effort", gripper_sample->effort},
                         {"holding", gripper_sample->holding}};
    } else {
      line["gripper"] = nullptr;
    }
    {
      std::lock_guard lock(state_mutex);
      line["mode"] = toString(mode);
      if (target) {
        line["target"] = {target->x(), target->y(), target->z()};
      } else {
        line["target"] = nullptr;
      }
      line["active"] = active.empty() ? nlohmann::json(nullptr) : nlohmann::json(active);
      if (commanding && command_kind == CommandKind::kTwist) {
        line["command"] = {
            {"kind", "twist"},
            {"linear",
             {twist_command.linear.x(), twist_command.linear.y(), twist_command.linear.z()}},
            {"angular",
             {twist_command.angular.x(), twist_command.angular.y(), twist_command.angular.z()}}};
      } else if (commanding) {
        line["command"] = {{"kind", "joint_velocity"}, {"joint_velocity", command_velocity}};
      } else {
        line["command"] = nullptr;
      }
    }
    run_log << line.dump() << '\n' << std::flush;
  }

  /// Calls `step` every `period`; with `on_observation`, also as soon as the camera published a
  /// new observation (the tree acts on a frame without waiting for its next period).
  void loop(Duration period, const std::function<void()>& step, bool on_observation = false) {
    Timestamp next = clock_.now();
    while (!stopping.load()) {
      if (on_observation) observation_ready.store(false);
      step();
      next += period;
      const Timestamp now = clock_.now();
      if (next + 5 * period < now) next = now;  // overrun: skip missed steps, do not burst
      waitUntil(next, on_observation ? &observation_ready : nullptr);
    }
  }

  /// The camera thread: blocks in grab() on cameras that block, polls every 2 ms otherwise.
  void cameraLoop(Daemon& owner) {
    while (!stopping.load()) {
      if (!owner.stepCamera(std::chrono::milliseconds(100))) {
        waitUntil(clock_.now() + std::chrono::milliseconds(2));
      }
    }
  }

  void waitUntil(Timestamp deadline, const std::atomic<bool>* early = nullptr) {
    std::unique_lock lock(wake_mutex);
    while (!stopping.load()) {
      if (early && early->load()) return;
      const Duration remaining = deadline - clock_.now();
      if (remaining <= Duration::zero()) return;
      // Capped so that a simulated clock advanced by someone else is noticed soon.
      wake.wait_for(lock, std::min<Duration>(remaining, std::chrono::milliseconds(early ? 1 : 5)));
    }
  }

  /// One twist-controller step on the measured joints. Caller holds state_mutex.
  void twistVelocityLocked(Timestamp now, std::vector<double>& out) {
    Impl& d = *this;
    if (!d.twist_active) {
      motion::JointVector v = motion::JointVector::Zero();
      for (int i = 0; i < motion::kArmDof && i < static_cast<int>(d.joint_scratch.velocity.size());
           ++i) {
        v[i] = d.joint_scratch.velocity[static_cast<std::size_t>(i)];
      }
      d.twist->reset(v);
      d.twist_active = true;
      d.twist_stamp = Timestamp{-1};
    }
    if (d.twist_stamp != d.command_stamp) {
      motion::TwistCommand scaled = d.twist_command;
      const double k = d.speed_scale.load();
      scaled.linear *= k;
      scaled.angular *= k;
      scaled.stamp = d.command_stamp;
      d.twist->setCommand(scaled);
      d.twist_stamp = d.command_stamp;
    }
    motion::JointVector q = motion::JointVector::Zero();
    for (int i = 0; i < motion::kArmDof && i < static_cast<int>(d.joint_scratch.position.size());
         ++i) {
      q[i] = d.joint_scratch.position[static_cast<std::size_t>(i)];
    }
    const motion::TwistStepResult r = d.twist->step(now, q);
    for (int i = 0; i < motion::kArmDof; ++i) out[static_cast<std::size_t>(i)] = r.velocity[i];
  }

  DaemonConfig config;
  DeviceSet devices;
  const Clock& clock_;
  DaemonOptions options;
  Logger log;
  drivers::ArmInfo arm_info;
  std::unique_ptr<bt::NodeRegistry> registry;
  std::ofstream run_log;
  std::unique_ptr<FrameRecorder> recorder;  // <record>: camera frames (camera thread only)
  bool record_end_logged = false;           // the failure or the limit that ended it was logged
  bool first_frame_logged = false;          // the camera's mode was logged at its first frame
  perception::ExposureWatch exposure_watch;  // camera thread only: is the picture too bright?
  Timestamp last_exposure_check{0};          // camera thread only
  bool exposure_logged = false;              // camera thread only: the first reading was said

  // Lock order: tree_mutex before state_mutex; obs_mutex and sample_mutex are leaves.
  mutable std::mutex tree_mutex;  // the tree and the watched files
  std::unique_ptr<bt::Tree> tree;
  WatchedFile tree_watch;
  std::vector<WatchedFile> include_watches;  // files the tree file includes
  WatchedFile layout_watch;
  Timestamp next_poll{0};
  std::uint64_t ticks = 0;
  std::optional<bt::NodeStatus> last_result;

  mutable std::mutex state_mutex;  // mode, the command, faults
  DaemonMode mode = DaemonMode::kIdle;
  enum class CommandKind { kJointVelocity, kTwist };
  bool have_command = false;
  CommandKind command_kind = CommandKind::kJointVelocity;
  std::vector<double> command_velocity;
  motion::TwistCommand twist_command;
  std::optional<Eigen::Vector3d> target;
  std::string active;  // activeAction() after the last tick
  DaemonStatus::Latency latency;
  std::uint64_t latency_sequence = 0;
  Timestamp command_stamp{0};
  bool commanding = false;  // the control loop is sending velocity commands to the arm
  bool halt_requested = false;
  Timestamp running_since{0};
  std::deque<FaultRecord> errors;
  bool last_reload_ok = true;
  std::vector<std::string> last_reload_diagnostics;
  std::uint64_t layout_version = 0;

  mutable std::mutex obs_mutex;  // camera -> everyone
  perception::SpotObservation observation;
  std::shared_ptr<const perception::KeyboardLayout> layout;
  std::uint64_t frames = 0;
  std::optional<Timestamp> last_frame_arrival;
  bool have_sequence = false;
  std::uint64_t last_sequence = 0;
  std::uint64_t rejected_frames = 0;  // new numbers, but not new frames (rejectedFrame)
  // Why the newest frame was not new (rejectedFrame()), or null (under obs_mutex).
  const char* rejecting = nullptr;
  // The colour picture of the last new frame and its sequence number (camera thread only; the
  // storage is reused).
  std::vector<std::uint8_t> last_picture;
  std::uint64_t last_picture_sequence = 0;

  mutable std::mutex sample_mutex;  // control loop -> status
  drivers::JointState joint_sample;
  std::optional<drivers::GripperState> gripper_sample;
  drivers::JointState joint_scratch;              // control thread only
  drivers::JointVelocityCommand command_scratch;  // control thread only
  Timestamp next_run_log{0};
  std::atomic<double> speed_scale{1.0};
  std::unique_ptr<motion::CollisionWorld> twist_world;  // control thread only
  std::unique_ptr<motion::TwistController> twist;       // control thread only
  bool twist_active = false;                            // under state_mutex
  Timestamp twist_stamp{0};                             // control thread only
  std::atomic<bool> observation_ready{false};           // camera -> tree thread: tick now

  std::atomic<bool> stopping{false};
  std::mutex wake_mutex;
  std::condition_variable wake;
  std::vector<std::thread> threads;
};

Daemon::Daemon(DaemonConfig config, DeviceSet devices, const Clock& clock,
               RegistryFactory make_registry, DaemonOptions options)
    : impl_(std::make_unique<Impl>(std::move(config), std::move(devices), clock,
                                   std::move(options))) {
  Impl& d = *impl_;
  d.registry = std::make_unique<bt::NodeRegistry>(make_registry(d));
  if (!d.config.keyboard_layout.empty()) {
    std::vector<std::string> problems;
    d.layout = loadLayout(d.config.keyboard_layout, problems);
    if (!problems.empty()) {
      std::string text = "invalid keyboard layout:";
      for (const auto& p : problems) text += "\n" + p;
      throw std::runtime_error(text);
    }
    d.layout_watch.path = d.config.keyboard_layout;
    d.layout_watch.remember();
  }
  bt::XmlLoader loader(*d.registry, d.loadOptions(d.config.tree_file));
  d.tree = std::make_unique<bt::Tree>(loader.buildFromFile(d.config.tree_file, clock));
  d.watchTreeFiles(d.config.tree_file, loader.validateFile(d.config.tree_file).files);
  d.next_poll = clock.now() + d.config.rates.reload_poll;
  if (!d.config.run_log.empty()) {
    d.run_log.open(d.config.run_log, std::ios::app);
    if (!d.run_log) {
      throw std::runtime_error("cannot open the run log '" + d.config.run_log.string() + "'");
    }
  }
  if (d.config.record) {
    drivers::RecorderParams params;
    params.png_compression = d.config.record->png_compression;
    try {
      d.recorder = std::make_unique<FrameRecorder>(
          d.config.record->dir, params, static_cast<std::size_t>(d.config.record->max_frames));
    } catch (const std::runtime_error& e) {
      throw ConfigError(configName(d.config), d.config.record->line,
                        std::string("cannot record the camera frames: ") + e.what());
    }
    d.log.info("recording the camera frames to " + d.config.record->dir.string());
  }
  d.log.info("daemon ready: tree '" + d.tree->mainTreeId() + "' from " +
             d.config.tree_file.string() + ", arm '" + d.arm_info.name + "', camera '" +
             d.devices.camera->info().name + "'");
  if (d.config.autostart) start();
}

Daemon::~Daemon() {
  stopThreads();
  impl_->devices.arm->stop();
  if (impl_->recorder) {
    impl_->recorder->flush();
    const FrameRecorderStats r = impl_->recorder->stats();
    impl_->log.info("recorded " + std::to_string(r.written) + " camera frames to " +
                    impl_->recorder->directory().string() + " (" + std::to_string(r.dropped) +
                    " dropped while the writer was busy)" +
                    (r.failed          ? "; the recording ended on an error: " + r.error
                     : r.limit_reached ? "; it ended at its max_frames"
                                       : ""));
  }
}

namespace {

// The camera's mode, said once at its first frame. The detectors were built for a D435's
// 640x480 (focal length 615 px): a camera that shows the spot larger than about 1.25 times that
// gets more false frames and a slower detector (perception/README.md, "Camera modes").
void logCameraMode(Logger& log, const drivers::CameraIntrinsics& K) {
  std::ostringstream mode;
  mode << "camera: " << K.width << "x" << K.height << " frames, focal length " << K.fx << " x "
       << K.fy << " px";
  log.info(mode.str());
  const drivers::CameraIntrinsics built_for;  // the default: a D435 at 640x480
  if (std::max(K.fx, K.fy) > 1.25 * built_for.fy) {
    std::ostringstream warning;
    warning << mode.str() << ": the spot detectors were built for " << built_for.width << "x"
            << built_for.height << " at " << built_for.fy
            << " px; at this scale they report more false spots and take longer "
               "(perception/README.md, \"Camera modes\"); a 640x480 or 848x480 mode is better";
    log.warn(warning.str());
  }
}

using ExposureWatchChange = perception::ExposureWatch::Change;

// How often the camera thread reads how brightly the pictures are exposed (up to about 1 ms
// of work, on one frame in 300 of a 30 Hz camera).
constexpr Duration kExposureCheckPeriod = std::chrono::seconds(10);

// The camera's exposure: the first frame's is logged; later a warning when the pictures become
// so bright that their brightest parts clip (a spot on white paper then hardly shows), and a
// line when they are fine again (perception/exposure_check.h).
// `first`: nothing said yet. Returns false for a frame without a picture (the simulated
// world's fast mode), of which nothing is said.
bool checkExposure(Logger& log, perception::ExposureWatch& watch, const drivers::ColorImage& image,
                   bool first) {
  const perception::ExposureReading r = perception::readExposure(image);
  if (r.samples == 0) return false;
  const ExposureWatchChange change = watch.update(r);
  std::ostringstream said;
  said << "camera exposure: the brightest 2 % of the picture reach level " << r.bright_level
       << " of 255";
  const std::string aim = perception::exposureAim();
  if (change == ExposureWatchChange::kBecameOverexposed) {
    said << ": white and pale things are at the white level, where a spot on them cannot show; "
            "lower the colour camera's exposure"
         << aim;
    log.warn(said.str());
  } else if (change == ExposureWatchChange::kRecovered) {
    said << ": no longer over-exposed" << aim;
    log.info(said.str());
  } else if (first) {
    log.info(said.str() + aim);
  }
  return true;
}

}  // namespace

bool Daemon::stepCamera(Duration wait) {
  Impl& d = *impl_;
  std::optional<drivers::RgbdFrame> frame = d.devices.camera->grab(wait);
  if (!frame) return false;
  const bool is_new = !d.have_sequence || frame->sequence != d.last_sequence;
  if (!is_new) return false;  // a frozen camera repeating its last frame is not a new frame
  d.have_sequence = true;
  d.last_sequence = frame->sequence;
  if (d.rejectedFrame(*frame, d.clock_.now()) != nullptr) return false;
  const Timestamp now = d.clock_.now();
  if (!d.first_frame_logged) {
    d.first_frame_logged = true;
    logCameraMode(d.log, frame->intrinsics);
  }
  if (!d.exposure_logged || now - d.last_exposure_check >= kExposureCheckPeriod) {
    d.last_exposure_check = now;
    if (checkExposure(d.log, d.exposure_watch, frame->color, !d.exposure_logged)) {
      d.exposure_logged = true;
    }
  }
  if (d.recorder) {
    d.recorder->offer(*frame);
    if (!d.record_end_logged) {
      const FrameRecorderStats r = d.recorder->stats();
      if (r.failed) {
        d.record_end_logged = true;
        d.log.warn("the recording of the camera frames ended: " + r.error);
      } else if (r.limit_reached) {
        d.record_end_logged = true;
        d.log.info("the recording of the camera frames ends at its max_frames (" +
                   std::to_string(d.config.record->max_frames) + ")");
      }
    }
  }
  const perception::SpotObservation obs = d.options.processor->process(*frame);
  const Timestamp arrival = d.clock_.now();
  {
    std::lock_guard lock(d.obs_mutex);
    d.observation = obs;
    d.last_frame_arrival = arrival;
    ++d.frames;
  }
  d.observation_ready.store(true);
  d.wake.notify_all();
  return true;
}

void Daemon::stepTree() {
  Impl& d = *impl_;
  std::lock_guard tree_lock(d.tree_mutex);
  d.pollFilesLocked();
  bool running = false;
  bool halt_now = false;
  {
    std::lock_guard lock(d.state_mutex);
    halt_now = std::exchange(d.halt_requested, false);
    running = d.mode == DaemonMode::kRunning;
  }
  // Never halt under state_mutex: halted nodes call back into RobotContext, which takes it.
  if (halt_now) d.haltTreeLocked();
  if (!running) return;
  try {
    const bt::NodeStatus result = d.tree->tickOnce();
    ++d.ticks;
    std::string active = activeAction(*d.tree);
    {
      std::lock_guard lock(d.state_mutex);
      if (active != d.active) d.active = std::move(active);
    }
    if (bt::isCompleted(result)) {
      d.last_result = result;
      d.tree->haltTree();  // back to IDLE so a later start begins from the root
      std::lock_guard lock(d.state_mutex);
      if (d.mode == DaemonMode::kRunning) d.mode = DaemonMode::kIdle;
      d.have_command = false;
      d.log.info("tree '" + d.tree->mainTreeId() +
                 "' finished: " + std::string(bt::toString(result)));
    }
  } catch (const bt::NodeError& e) {
    d.last_result = bt::NodeStatus::Failure;
    std::lock_guard lock(d.state_mutex);
    d.enterFaultLocked("node", e.path(), e.what());
    d.halt_requested = false;  // the engine halted the tree already
  } catch (const std::exception& e) {
    d.last_result = bt::NodeStatus::Failure;
    d.haltTreeLocked();
    std::lock_guard lock(d.state_mutex);
    d.enterFaultLocked("node", "", e.what());
    d.halt_requested = false;
  }
}

void Daemon::stepControl() {
  Impl& d = *impl_;
  const Timestamp now = d.clock_.now();
  d.devices.arm->readState(d.joint_scratch);  // the twist controller needs the measured joints
  const drivers::Fault arm_fault = d.devices.arm->fault();
  std::optional<Timestamp> last_frame;
  const char* rejecting = nullptr;  // a kRejected... reason: copied without allocating
  {
    std::lock_guard lock(d.obs_mutex);
    last_frame = d.last_frame_arrival;
    rejecting = d.rejecting;
  }
  bool halt_tree = false;
  {
    std::lock_guard lock(d.state_mutex);
    const bool active = d.mode == DaemonMode::kRunning;
    if (active && arm_fault.active()) {
      d.enterFaultLocked(
          "arm", "",
          "arm fault " + std::string(drivers::toString(arm_fault.code)) + ": " + arm_fault.message);
    } else if (active) {
      const Timestamp since = std::max(d.running_since, last_frame.value_or(d.running_since));
      if (now - since > d.config.rates.camera_timeout) {
        d.enterFaultLocked("camera", "",
                           "no camera frame for " + seconds(now - since) + " (camera_timeout_s " +
                               seconds(d.config.rates.camera_timeout) + ")" +
                               (rejecting == nullptr ? "" : "; " + std::string(rejecting)));
      }
    }
    const bool fresh = d.have_command && now - d.command_stamp <= d.config.rates.command_timeout;
    if (d.mode == DaemonMode::kRunning && fresh) {
      drivers::JointVelocityCommand& cmd = d.command_scratch;  // reuses its storage
      if (d.command_kind == Impl::CommandKind::kTwist) {
        cmd.velocity.resize(motion::kArmDof);
        d.twistVelocityLocked(now, cmd.velocity);
      } else {
        cmd.velocity = d.command_velocity;
        d.twist_active = false;
      }
      cmd.stamp = now;
      // The arm's own watchdog ends the motion when the tree's command would expire, even if
      // this loop stalls.
      cmd.valid_for = d.command_stamp + d.config.rates.command_timeout - now;
      if (cmd.valid_for <= Duration::zero()) cmd.valid_for = Duration{1};
      const drivers::CommandStatus s = d.devices.arm->commandVelocities(cmd);
      if (s == drivers::CommandStatus::kAccepted) {
        d.commanding = true;
      } else if (s != drivers::CommandStatus::kRejectedFault) {  // faults: handled next step
        d.enterFaultLocked(
            "command", "",
            "the arm rejected the velocity command: " + std::string(drivers::toString(s)));
      }
    } else if (d.commanding) {
      d.commanding = false;
      d.have_command = false;
      d.twist_active = false;
      // Only a velocity motion is ours to stop: a trajectory sent since belongs to its node.
      if (d.devices.arm->activity() != drivers::ArmActivity::kTrajectory) d.devices.arm->stop();
      if (d.mode == DaemonMode::kRunning) d.log.info("velocity command expired; arm stopped");
    }
    halt_tree = d.halt_requested;
  }
  if (halt_tree) {
    std::lock_guard tree_lock(d.tree_mutex);
    bool halt_now = false;
    {
      std::lock_guard lock(d.state_mutex);
      halt_now = std::exchange(d.halt_requested, false);
    }
    if (halt_now) d.haltTreeLocked();
  }
  std::optional<drivers::GripperState> grip;
  if (d.devices.gripper) grip = d.devices.gripper->state();
  {
    std::lock_guard lock(d.sample_mutex);
    d.joint_sample = d.joint_scratch;
    d.gripper_sample = grip;
  }
  d.writeRunLog(now);
}

void Daemon::startThreads() {
  Impl& d = *impl_;
  if (!d.threads.empty()) return;
  d.stopping = false;
  d.threads.emplace_back([&d, this] { d.cameraLoop(*this); });
  d.threads.emplace_back([&d, this] {
    d.loop(
        fromSeconds(1.0 / d.config.rates.tree_hz), [this] { stepTree(); }, true);
  });
  d.threads.emplace_back([&d, this] {
    d.loop(fromSeconds(1.0 / d.config.rates.control_hz), [this] { stepControl(); });
  });
  d.log.info("threads started: tree " + std::to_string(d.config.rates.tree_hz) + " Hz, control " +
             std::to_string(d.config.rates.control_hz) + " Hz");
}

void Daemon::stopThreads() {
  Impl& d = *impl_;
  {
    std::lock_guard lock(d.wake_mutex);
    d.stopping = true;
  }
  d.wake.notify_all();
  for (auto& t : d.threads) t.join();
  d.threads.clear();
}

void Daemon::shutdown() {
  Impl& d = *impl_;
  {
    std::lock_guard tree_lock(d.tree_mutex);
    {
      std::lock_guard lock(d.state_mutex);
      d.have_command = false;
      d.commanding = false;
      if (d.mode == DaemonMode::kRunning) d.mode = DaemonMode::kIdle;
      d.devices.arm->stop();
    }
    d.haltTreeLocked();
  }
  stopThreads();
  d.devices.arm->stop();
  if (d.run_log.is_open()) d.run_log.flush();
  d.log.info("daemon stopped; arm stopped");
}

ActionResult Daemon::start() {
  Impl& d = *impl_;
  const ActionResult refused{false, "emergency stop engaged: POST /reset first", {}};
  std::lock_guard tree_lock(d.tree_mutex);
  {
    std::lock_guard lock(d.state_mutex);
    if (d.mode == DaemonMode::kEStopped) return refused;
    if (d.mode == DaemonMode::kRunning) return {true, "already running", {}};
    if (d.devices.arm->fault().active() &&
        d.devices.arm->clearFault() != drivers::CommandStatus::kAccepted) {
      return {false, "arm fault persists: " + d.devices.arm->fault().message, {}};
    }
  }
  d.haltTreeLocked();  // from the root; outside state_mutex (halted nodes call the context)
  std::lock_guard lock(d.state_mutex);
  if (d.mode == DaemonMode::kEStopped) return refused;  // an e-stop came in meanwhile
  d.halt_requested = false;
  d.mode = DaemonMode::kRunning;
  d.running_since = d.clock_.now();
  d.log.info("tree '" + d.tree->mainTreeId() + "' started");
  return {true, "started", {}};
}

ActionResult Daemon::stop() {
  Impl& d = *impl_;
  std::lock_guard tree_lock(d.tree_mutex);
  {
    std::lock_guard lock(d.state_mutex);
    d.devices.arm->stop();
    d.have_command = false;
    d.commanding = false;
    if (d.mode == DaemonMode::kRunning) d.mode = DaemonMode::kIdle;
  }
  d.haltTreeLocked();
  d.log.info("stopped: tree halted, arm stopped");
  return {true, "stopped", {}};
}

ActionResult Daemon::halt() {
  Impl& d = *impl_;
  std::lock_guard tree_lock(d.tree_mutex);
  {
    std::lock_guard lock(d.state_mutex);
    d.have_command = false;
    if (d.mode == DaemonMode::kRunning) d.mode = DaemonMode::kIdle;
  }
  d.haltTreeLocked();
  d.log.info("tree halted");
  return {true, "halted", {}};
}

ActionResult Daemon::estop() {
  Impl& d = *impl_;
  {
    // The arm first, before waiting for a tick to end.
    std::lock_guard lock(d.state_mutex);
    d.devices.arm->stop();
    d.mode = DaemonMode::kEStopped;
    d.have_command = false;
    d.commanding = false;
    d.recordErrorLocked("estop", "", "emergency stop requested");
    d.log.warn("EMERGENCY STOP: arm stopped; start refused until reset");
  }
  std::lock_guard tree_lock(d.tree_mutex);
  d.haltTreeLocked();
  return {true, "emergency stop engaged", {}};
}

ActionResult Daemon::reset() {
  Impl& d = *impl_;
  std::lock_guard lock(d.state_mutex);
  if (d.devices.arm->clearFault() != drivers::CommandStatus::kAccepted) {
    return {false, "arm fault persists: " + d.devices.arm->fault().message, {}};
  }
  if (d.devices.gripper) d.devices.gripper->clearFault();
  if (d.mode != DaemonMode::kRunning) d.mode = DaemonMode::kIdle;
  d.log.info("reset: faults cleared");
  return {true, "reset", {}};
}

ActionResult Daemon::loadTreeFile(const std::filesystem::path& file) {
  Impl& d = *impl_;
  std::lock_guard tree_lock(d.tree_mutex);
  return d.loadFileLocked(file);
}

ActionResult Daemon::loadTreeText(const std::string& xml, const std::string& name) {
  Impl& d = *impl_;
  ActionResult result;
  bt::XmlLoader loader(*d.registry, d.loadOptions());
  auto next =
      d.buildTree([&] { return loader.validateText(xml, name); },
                  [&] { return loader.buildFromText(xml, d.clock_, nullptr, name); }, name, result);
  if (!next) return result;
  std::lock_guard tree_lock(d.tree_mutex);
  d.swapTreeLocked(std::move(next), name);
  d.tree_watch = WatchedFile{};
  d.include_watches.clear();
  result.message = "tree '" + d.tree->mainTreeId() + "' loaded";
  return result;
}

DaemonStatus Daemon::status() const {
  const Impl& d = *impl_;
  DaemonStatus s;
  const Timestamp now = d.clock_.now();
  {
    std::lock_guard tree_lock(d.tree_mutex);
    s.tree_id = d.tree->mainTreeId();
    s.tree_file = d.tree_watch.path;
    s.tree_status = d.tree->status();
    s.last_result = d.last_result;
    s.ticks = d.ticks;
    for (const bt::TreeNode* n : d.tree->nodes()) {
      s.nodes.push_back({n->path(), n->registrationId(), n->status()});
    }
    std::lock_guard lock(d.state_mutex);
    s.mode = d.mode;
    if (d.commanding) s.command = d.command_velocity;
    s.errors.assign(d.errors.begin(), d.errors.end());
    s.last_reload_ok = d.last_reload_ok;
    s.last_reload_diagnostics = d.last_reload_diagnostics;
    s.layout_version = d.layout_version;
    s.active = d.active;
    s.latency = d.latency;
  }
  {
    std::lock_guard lock(d.obs_mutex);
    s.observation = d.observation;
    s.frames = d.frames;
    s.rejected_frames = d.rejected_frames;
    if (d.last_frame_arrival) s.frame_age = now - *d.last_frame_arrival;
  }
  {
    std::lock_guard lock(d.sample_mutex);
    s.joints = d.joint_sample;
    s.gripper = d.gripper_sample;
  }
  if (d.recorder) {
    const FrameRecorderStats r = d.recorder->stats();
    s.recording = DaemonStatus::Recording{d.recorder->directory(), r.written, r.dropped,
                                          r.limit_reached, r.error};
  }
  s.arm_activity = std::string(drivers::toString(d.devices.arm->activity()));
  const drivers::Fault f = d.devices.arm->fault();
  if (f.active()) s.arm_fault = std::string(drivers::toString(f.code)) + ": " + f.message;
  return s;
}

Logger& Daemon::logger() { return impl_->log; }
RobotContext& Daemon::context() { return *impl_; }

}  // namespace laserbt::daemon
