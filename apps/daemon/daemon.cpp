#include "apps/daemon/daemon.h"

#include <tinyxml2.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <fstream>
#include <mutex>
#include <stdexcept>
#include <system_error>
#include <thread>
#include <utility>

#include "bt_nodes/tree.h"
#include "bt_nodes/xml_loader.h"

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

std::vector<std::string> checkWellFormedXml(const std::filesystem::path& file) {
  tinyxml2::XMLDocument doc;
  if (doc.LoadFile(file.string().c_str()) != tinyxml2::XML_SUCCESS) {
    return {file.string() + ":" + std::to_string(doc.ErrorLineNum()) +
            ": error: malformed XML: " + doc.ErrorStr()};
  }
  return {};
}

std::vector<std::string> diagnosticLines(const bt::ValidationReport& report) {
  std::vector<std::string> out;
  for (const auto& d : report.diagnostics) out.push_back(d.toString());
  return out;
}

}  // namespace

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
    if (!options.layout_validator) options.layout_validator = checkWellFormedXml;
    arm_info = devices.arm->info();
  }

  // ---- RobotContext ----
  perception::SpotObservation latestObservation() const override {
    std::lock_guard lock(obs_mutex);
    return observation;
  }
  void commandJointVelocity(const std::vector<double>& velocity) override {
    std::lock_guard lock(state_mutex);
    command_velocity = velocity;
    command_stamp = clock_.now();
    have_command = true;
  }
  void clearCommand() override {
    std::lock_guard lock(state_mutex);
    have_command = false;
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

  ActionResult loadFileLocked(const std::filesystem::path& file) {
    ActionResult result;
    bt::XmlLoader loader(*registry, loadOptions(file));
    auto next =
        buildTree([&] { return loader.validateFile(file); },
                  [&] { return loader.buildFromFile(file, clock_); }, file.string(), result);
    tree_watch.path = file;
    tree_watch.remember();  // an invalid file is not retried until it changes again
    if (!next) return result;
    swapTreeLocked(std::move(next), file.string());
    result.message = "tree '" + tree->mainTreeId() + "' loaded";
    return result;
  }

  void pollFilesLocked() {
    const Timestamp now = clock_.now();
    if (now < next_poll) return;
    next_poll = now + config.rates.reload_poll;
    if (tree_watch.changed()) {
      log.info("tree file " + tree_watch.path.string() + " changed; reloading");
      loadFileLocked(tree_watch.path);
    }
    if (layout_watch.changed()) {
      layout_watch.remember();
      const auto problems = options.layout_validator(layout_watch.path);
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
    line["frame"] = {{"sequence", obs.sequence}, {"stamp_ns", obs.stamp.count()}};
    if (obs.present) {
      line["spot"] = {{"pixel", {obs.pixel.x(), obs.pixel.y()}},
                      {"point", {obs.point.x(), obs.point.y(), obs.point.z()}},
                      {"confidence", obs.confidence}};
    } else {
      line["spot"] = nullptr;
    }
    line["joints"] = {{"position", joint_sample.position}, {"velocity", joint_sample.velocity}};
    if (gripper_sample) {
      line["gripper"] = {{"position", gripper_sample->position},
                         {"effort", gripper_sample->effort}};
    } else {
      line["gripper"] = nullptr;
    }
    {
      std::lock_guard lock(state_mutex);
      line["mode"] = toString(mode);
      if (commanding) {
        line["command"] = {{"joint_velocity", command_velocity}};
      } else {
        line["command"] = nullptr;
      }
    }
    run_log << line.dump() << '\n' << std::flush;
  }

  void loop(Duration period, void (Daemon::*step)(), Daemon& owner) {
    Timestamp next = clock_.now();
    while (!stopping.load()) {
      (owner.*step)();
      next += period;
      const Timestamp now = clock_.now();
      if (next + 5 * period < now) next = now;  // overrun: skip missed steps, do not burst
      waitUntil(next);
    }
  }

  void waitUntil(Timestamp deadline) {
    std::unique_lock lock(wake_mutex);
    while (!stopping.load()) {
      const Duration remaining = deadline - clock_.now();
      if (remaining <= Duration::zero()) return;
      // Capped so that a simulated clock advanced by someone else is noticed soon.
      wake.wait_for(lock, std::min<Duration>(remaining, std::chrono::milliseconds(5)));
    }
  }

  DaemonConfig config;
  DeviceSet devices;
  const Clock& clock_;
  DaemonOptions options;
  Logger log;
  drivers::ArmInfo arm_info;
  std::unique_ptr<bt::NodeRegistry> registry;
  std::ofstream run_log;

  // Lock order: tree_mutex before state_mutex; obs_mutex and sample_mutex are leaves.
  mutable std::mutex tree_mutex;  // the tree and the watched files
  std::unique_ptr<bt::Tree> tree;
  WatchedFile tree_watch;
  WatchedFile layout_watch;
  Timestamp next_poll{0};
  std::uint64_t ticks = 0;
  std::optional<bt::NodeStatus> last_result;

  mutable std::mutex state_mutex;  // mode, the command, faults
  DaemonMode mode = DaemonMode::kIdle;
  bool have_command = false;
  std::vector<double> command_velocity;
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
  std::uint64_t frames = 0;
  std::optional<Timestamp> last_frame_arrival;
  bool have_sequence = false;
  std::uint64_t last_sequence = 0;

  mutable std::mutex sample_mutex;  // control loop -> status
  drivers::JointState joint_sample;
  std::optional<drivers::GripperState> gripper_sample;
  drivers::JointState joint_scratch;              // control thread only
  drivers::JointVelocityCommand command_scratch;  // control thread only
  Timestamp next_run_log{0};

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
    const auto problems = d.options.layout_validator(d.config.keyboard_layout);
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
  d.tree_watch.path = d.config.tree_file;
  d.tree_watch.remember();
  d.next_poll = clock.now() + d.config.rates.reload_poll;
  if (!d.config.run_log.empty()) {
    d.run_log.open(d.config.run_log, std::ios::app);
    if (!d.run_log) {
      throw std::runtime_error("cannot open the run log '" + d.config.run_log.string() + "'");
    }
  }
  d.log.info("daemon ready: tree '" + d.tree->mainTreeId() + "' from " +
             d.config.tree_file.string() + ", arm '" + d.arm_info.name + "', camera '" +
             d.devices.camera->info().name + "'");
  if (d.config.autostart) start();
}

Daemon::~Daemon() {
  stopThreads();
  impl_->devices.arm->stop();
}

void Daemon::stepCamera() {
  Impl& d = *impl_;
  std::optional<drivers::RgbdFrame> frame = d.devices.camera->grab(Duration::zero());
  if (!frame) return;
  const bool is_new = !d.have_sequence || frame->sequence != d.last_sequence;
  if (!is_new) return;  // a frozen camera repeating its last frame is not a new frame
  d.have_sequence = true;
  d.last_sequence = frame->sequence;
  const perception::SpotObservation obs = d.options.processor->process(*frame);
  const Timestamp arrival = d.clock_.now();
  std::lock_guard lock(d.obs_mutex);
  d.observation = obs;
  d.last_frame_arrival = arrival;
  ++d.frames;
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
  const drivers::Fault arm_fault = d.devices.arm->fault();
  std::optional<Timestamp> last_frame;
  {
    std::lock_guard lock(d.obs_mutex);
    last_frame = d.last_frame_arrival;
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
                               seconds(d.config.rates.camera_timeout) + ")");
      }
    }
    const bool fresh = d.have_command && now - d.command_stamp <= d.config.rates.command_timeout;
    if (d.mode == DaemonMode::kRunning && fresh) {
      drivers::JointVelocityCommand& cmd = d.command_scratch;  // reuses its storage
      cmd.velocity = d.command_velocity;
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
      d.devices.arm->stop();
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
  d.devices.arm->readState(d.joint_scratch);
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
  const double camera_hz = std::max(1.0, 2.0 * d.devices.camera->info().frame_rate_hz);
  d.threads.emplace_back(
      [&d, this, camera_hz] { d.loop(fromSeconds(1.0 / camera_hz), &Daemon::stepCamera, *this); });
  d.threads.emplace_back(
      [&d, this] { d.loop(fromSeconds(1.0 / d.config.rates.tree_hz), &Daemon::stepTree, *this); });
  d.threads.emplace_back([&d, this] {
    d.loop(fromSeconds(1.0 / d.config.rates.control_hz), &Daemon::stepControl, *this);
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
  }
  {
    std::lock_guard lock(d.obs_mutex);
    s.observation = d.observation;
    s.frames = d.frames;
    if (d.last_frame_arrival) s.frame_age = now - *d.last_frame_arrival;
  }
  {
    std::lock_guard lock(d.sample_mutex);
    s.joints = d.joint_sample;
    s.gripper = d.gripper_sample;
  }
  s.arm_activity = std::string(drivers::toString(d.devices.arm->activity()));
  const drivers::Fault f = d.devices.arm->fault();
  if (f.active()) s.arm_fault = std::string(drivers::toString(f.code)) + ": " + f.message;
  return s;
}

Logger& Daemon::logger() { return impl_->log; }
RobotContext& Daemon::context() { return *impl_; }

}  // namespace laserbt::daemon
