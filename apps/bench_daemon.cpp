// `laserbt bench latency` and `laserbt bench soak`: the daemon end to end.
//
// latency: the daemon on wall time (SteadyClock) with the shipped laser interface tree, the
// default detector on rendered frames delivered at 30 Hz, and a simulated arm. The simulated
// user rests the spot on the z_plus jog button (the arm jogs up after the 1 s dwell), then
// moves it onto the table; every cycle measures, from the acquisition stamp of the first frame
// with the spot off the button, how long until the control loop stopped the arm, and from the
// moment the observation was published to that stop. The daemon's own frame-to-command figures
// come with it.
//
// soak: the daemon on the simulated world in lockstep, paced at --speed times real time, with
// a simulated user pointing at random places, buttons and away for --sim-hours; resident
// memory is sampled every simulated minute. Fails when it grows more than 5 MB after warm-up.

#include <nlohmann/json.hpp>

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <mutex>
#include <random>
#include <thread>
#include <vector>

#include "apps/bench_stats.h"
#include "apps/benches.h"
#include "apps/daemon/daemon.h"
#include "apps/registry.h"
#include "apps/sim/sim_session.h"
#include "core/clock.h"
#include "drivers/sim/camera_renderer.h"
#include "drivers/sim/reference_scene.h"
#include "drivers/sim/scene.h"
#include "drivers/sim/world/sim_arm.h"
#include "drivers/sim/world/simulated_user.h"
#include "motion/reference_scene.h"
#include "perception/keyboard_layout.h"
#include "perception/spot_detector.h"
#include "perception/spot_pipeline.h"

namespace laserbt::apps {

namespace {

namespace world = drivers::sim::world;
using Clock_t = SteadyClock;

// ---- latency --------------------------------------------------------------------------------

/// Frames at 30 Hz on wall time: the `on` frames (the spot on the button), then the `off` frames
/// (the spot on the table), repeated. grab() blocks until the next frame is due and stamps it
/// then. Each frame is rendered on its own, with the user's tremor: a picture repeated under
/// fresh stamps is a steady light to the pipeline, and is dropped (perception/
/// steady_light_filter.h).
class PacedCamera final : public drivers::Camera {
 public:
  PacedCamera(const Clock& clock, std::vector<drivers::RgbdFrame> on,
              std::vector<drivers::RgbdFrame> off)
      : clock_(clock),
        on_(std::move(on)),
        off_(std::move(off)),
        on_frames_(static_cast<int>(on_.size())),
        off_frames_(static_cast<int>(off_.size())),
        next_(clock.now()) {}

  std::optional<drivers::RgbdFrame> grab(Duration timeout) override {
    const Timestamp now = clock_.now();
    if (next_ - now > timeout) {
      std::this_thread::sleep_for(timeout);
      return std::nullopt;
    }
    if (next_ > now) std::this_thread::sleep_for(next_ - now);
    next_ += period_;
    const int phase =
        static_cast<int>(sequence_ % static_cast<std::uint64_t>(on_frames_ + off_frames_));
    drivers::RgbdFrame f = phase < on_frames_ ? on_[phase] : off_[phase - on_frames_];
    f.sequence = ++sequence_;
    f.stamp = clock_.now();
    if (phase == on_frames_) {
      std::lock_guard lock(mutex_);
      leave_stamps_.push_back(f.stamp);
    }
    return f;
  }
  drivers::CameraInfo info() const override {
    drivers::CameraInfo i;
    i.name = "bench:paced";
    i.intrinsics = on_.front().intrinsics;
    i.frame_rate_hz = 30.0;
    return i;
  }
  std::vector<Timestamp> leaveStamps() const {
    std::lock_guard lock(mutex_);
    return leave_stamps_;
  }
  Duration period() const { return period_; }

 private:
  const Clock& clock_;
  std::vector<drivers::RgbdFrame> on_, off_;
  int on_frames_, off_frames_;
  Timestamp next_;
  Duration period_ = fromSeconds(1.0 / 30.0);
  std::uint64_t sequence_ = 0;
  mutable std::mutex mutex_;
  std::vector<Timestamp> leave_stamps_;
};

/// The perception pipeline, timing each frame and recording when each observation was published.
class TimedPipeline final : public daemon::FrameProcessor {
 public:
  TimedPipeline(const Clock& clock, const Eigen::Isometry3d& X_BaseCamera)
      : clock_(clock),
        pipeline_(perception::makeSpotDetector(daemon::DaemonConfig{}.detector), X_BaseCamera) {}
  perception::SpotObservation process(const drivers::RgbdFrame& frame) override {
    const Timestamp t0 = clock_.now();
    perception::SpotObservation obs = pipeline_.process(frame);
    const Timestamp t1 = clock_.now();
    std::lock_guard lock(mutex_);
    if (obs.present) ++present_;
    last_point_ = obs.point;
    process_ms_.push_back(toSeconds(t1 - t0) * 1e3);
    published_.push_back({frame.stamp, t1});
    return obs;
  }
  std::size_t present() const {
    std::lock_guard lock(mutex_);
    return present_;
  }
  Eigen::Vector3d lastPoint() const {
    std::lock_guard lock(mutex_);
    return last_point_;
  }
  std::vector<double> processMs() const {
    std::lock_guard lock(mutex_);
    return process_ms_;
  }
  /// (frame stamp, when its observation was published), in processing order.
  std::vector<std::pair<Timestamp, Timestamp>> published() const {
    std::lock_guard lock(mutex_);
    return published_;
  }

 private:
  const Clock& clock_;
  perception::SpotPipeline pipeline_;
  mutable std::mutex mutex_;
  std::vector<double> process_ms_;
  std::vector<std::pair<Timestamp, Timestamp>> published_;
  std::size_t present_ = 0;
  Eigen::Vector3d last_point_ = Eigen::Vector3d::Zero();
};

/// A simulated arm on wall time that records when it was told to stop after moving.
class TimedArm final : public drivers::Arm {
 public:
  TimedArm(const Clock& clock, world::SimArmParams params) : clock_(clock), arm_(clock, params) {
    stepper_ = std::thread([this] {
      while (!quit_.load()) {
        arm_.step(clock_.now());
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
      }
    });
  }
  ~TimedArm() override {
    quit_ = true;
    stepper_.join();
  }
  drivers::ArmInfo info() const override { return arm_.info(); }
  void readState(drivers::JointState& out) override { arm_.readState(out); }
  drivers::CommandStatus commandPositions(const drivers::JointPositionCommand& c) override {
    return arm_.commandPositions(c);
  }
  drivers::CommandStatus commandVelocities(const drivers::JointVelocityCommand& c) override {
    if (!moving_.exchange(true)) {
      std::lock_guard lock(mutex_);
      starts_.push_back(clock_.now());
    }
    return arm_.commandVelocities(c);
  }
  drivers::CommandStatus commandTrajectory(const drivers::JointTrajectory& t) override {
    return arm_.commandTrajectory(t);
  }
  void stop() override {
    if (moving_.exchange(false)) {
      std::lock_guard lock(mutex_);
      stops_.push_back(clock_.now());
    }
    arm_.stop();
  }
  drivers::ArmActivity activity() override { return arm_.activity(); }
  drivers::Fault fault() override { return arm_.fault(); }
  drivers::CommandStatus clearFault() override { return arm_.clearFault(); }
  std::vector<Timestamp> stops() const {
    std::lock_guard lock(mutex_);
    return stops_;
  }
  std::vector<Timestamp> starts() const {
    std::lock_guard lock(mutex_);
    return starts_;
  }

 private:
  const Clock& clock_;
  world::SimArm arm_;
  std::atomic<bool> quit_{false};
  std::atomic<bool> moving_{false};
  mutable std::mutex mutex_;
  std::vector<Timestamp> stops_;
  std::vector<Timestamp> starts_;
  std::thread stepper_;
};

/// `frames` frames at 30 Hz of the simulated user resting the spot on `target`, with the user's
/// tremor (the beam cast from the head into the scene for every frame).
std::vector<drivers::RgbdFrame> renderResting(drivers::sim::CameraRenderer& renderer,
                                              const drivers::sim::Scene& scene,
                                              const Eigen::Vector3d& target, int frames,
                                              std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  const world::SimulatedUser user(world::UserParams{}, {}, target, seed);
  std::vector<drivers::RgbdFrame> out;
  for (int k = 0; k < frames; ++k) {
    const Timestamp t = fromSeconds(k / 30.0);
    drivers::sim::LaserSpot spot;
    spot.emitter = user.head();
    const auto hit = drivers::sim::castRay(scene, user.head(), user.laserDirection(t));
    if (hit) {
      spot.point = hit->point;
      spot.normal = hit->normal;
    } else {
      spot.point = target;
    }
    out.push_back(renderer.render(scene, spot, rng).frame);
  }
  return out;
}

}  // namespace

int runLatencyBench(const BenchOptions& options) {
  const Clock_t clock;
  const std::filesystem::path trees = sim::shippedTreesDirectory();
  const perception::KeyboardLayout layout =
      perception::loadKeyboardLayout((trees / "keyboards/paper_keyboard.xml").string());
  drivers::sim::CameraParams camera;
  drivers::sim::CameraRenderer renderer(camera);
  const drivers::sim::Scene scene = drivers::sim::makeReferenceScene();
  const Eigen::Vector3d on_button = layout.buttonCenterInBase("z_plus");
  const Eigen::Vector3d on_table(0.5, -0.2, 0.0);
  const int cycles = options.cycles > 0 ? options.cycles : 10;
  // 1.5 s on the button (1 s dwell, then 0.5 s of jogging), 0.5 s on the table (too short
  // for a 3 s target dwell).
  auto cam = std::make_unique<PacedCamera>(clock, renderResting(renderer, scene, on_button, 45, 5),
                                           renderResting(renderer, scene, on_table, 15, 6));
  PacedCamera* camera_ptr = cam.get();
  auto processor = std::make_unique<TimedPipeline>(clock, camera.X_BaseCamera);
  TimedPipeline* processor_ptr = processor.get();

  daemon::RobotSetup robot = daemon::referenceRobotSetup();
  world::SimArmParams arm_params;
  const motion::JointVector home = robot.named_poses.at("home");
  arm_params.initial_position.assign(home.data(), home.data() + motion::kArmDof);
  sim::setArmLimits(robot.model, arm_params.info);
  auto arm = std::make_unique<TimedArm>(clock, arm_params);
  TimedArm* arm_ptr = arm.get();

  daemon::DeviceSet devices;
  devices.camera = std::move(cam);
  devices.arm = std::move(arm);
  daemon::DaemonOptions dopts;
  dopts.processor = std::move(processor);
  dopts.robot = std::move(robot);
  dopts.include_roots.push_back(trees);
  daemon::DaemonConfig config;
  config.tree_file = trees / "laser_interface.xml";
  config.keyboard_layout = trees / "keyboards/paper_keyboard.xml";
  config.autostart = true;
  config.api.enabled = false;

  // The daemon owns the devices and the processor: everything they recorded is copied out
  // before it is destroyed at the end of this block.
  daemon::DaemonStatus status;
  std::vector<Timestamp> leaves, stops, starts;
  std::vector<double> process_ms;
  std::vector<std::pair<Timestamp, Timestamp>> published;
  std::size_t present = 0;
  double frame_interval_ms = 0.0;
  {
    daemon::Daemon d(
        config, std::move(devices), clock,
        [](daemon::RobotContext& context) { return makeRegistry(&context); }, std::move(dopts));
    d.startThreads();
    std::this_thread::sleep_for(std::chrono::milliseconds(2000 * cycles + 300));
    status = d.status();
    d.shutdown();
    leaves = camera_ptr->leaveStamps();
    stops = arm_ptr->stops();
    starts = arm_ptr->starts();
    process_ms = processor_ptr->processMs();
    published = processor_ptr->published();
    present = processor_ptr->present();
    frame_interval_ms = toSeconds(camera_ptr->period()) * 1e3;
  }
  const auto publishedAt = [&](Timestamp stamp) -> std::optional<Timestamp> {
    for (const auto& [s, t] : published) {
      if (s == stamp) return t;
    }
    return std::nullopt;
  };

  // Pair each "spot left the button" frame during a jog (one started since the previous leave)
  // with the first arm stop after it.
  std::vector<double> frame_to_stop, obs_to_stop;
  std::size_t missed = 0, jogs = 0;
  Timestamp previous_leave{0};
  for (const Timestamp leave : leaves) {
    const bool jogging = std::any_of(starts.begin(), starts.end(),
                                     [&](Timestamp t) { return t > previous_leave && t < leave; });
    previous_leave = leave;
    if (!jogging) continue;
    ++jogs;
    const auto it = std::lower_bound(stops.begin(), stops.end(), leave);
    if (it == stops.end() || *it - leave > std::chrono::milliseconds(500)) {
      ++missed;
      continue;
    }
    frame_to_stop.push_back(toSeconds(*it - leave) * 1e3);
    if (const auto at = publishedAt(leave)) obs_to_stop.push_back(toSeconds(*it - *at) * 1e3);
  }
  const double control_period_ms = 1e3 / config.rates.control_hz;

  std::printf("daemon latency, wall clock, %d jog cycles (spot on z_plus 1.5 s, off 0.5 s)\n",
              cycles);
  std::printf("  frame interval               %.1f ms\n", frame_interval_ms);
  std::printf(
      "  perception per frame         mean %.2f ms, p95 %.2f ms; spot in %zu of %zu frames\n",
      mean(process_ms), percentile(process_ms, 0.95), present, process_ms.size());
  for (const auto& e : status.errors)
    std::printf("  daemon error: %s: %s\n", e.kind.c_str(), e.message.c_str());
  std::printf("  frame -> command (daemon)    mean %.2f ms, max %.2f ms over %llu changes\n",
              status.latency.mean_ms, status.latency.max_ms,
              static_cast<unsigned long long>(status.latency.samples));
  std::printf(
      "  frame -> arm stop            mean %.2f ms, max %.2f ms (%zu of %zu cycles jogged, "
      "%zu stops missed)\n",
      mean(frame_to_stop), percentile(frame_to_stop, 1.0), jogs, leaves.size(), missed);
  std::printf("  observation -> arm stop      max %.2f ms (control period %.1f ms)\n",
              percentile(obs_to_stop, 1.0), control_period_ms);
  if (options.json) {
    nlohmann::json j = {{"bench", "latency"},
                        {"cycles", cycles},
                        {"frame_interval_ms", frame_interval_ms},
                        {"perception_ms_mean", mean(process_ms)},
                        {"perception_ms_p95", percentile(process_ms, 0.95)},
                        {"frame_to_command_ms_mean", status.latency.mean_ms},
                        {"frame_to_command_ms_max", status.latency.max_ms},
                        {"command_changes", status.latency.samples},
                        {"frame_to_stop_ms_mean", mean(frame_to_stop)},
                        {"frame_to_stop_ms_max", percentile(frame_to_stop, 1.0)},
                        {"observation_to_stop_ms_max", percentile(obs_to_stop, 1.0)},
                        {"control_period_ms", control_period_ms},
                        {"stops", frame_to_stop.size()},
                        {"jog_cycles", jogs},
                        {"missed", missed}};
    std::cout << j.dump() << "\n";
  }
  return missed == 0 && jogs > 0 ? 0 : 1;
}

// ---- soak -----------------------------------------------------------------------------------

namespace {

double residentMb() {
  std::ifstream statm("/proc/self/statm");
  long pages_total = 0, pages_resident = 0;
  statm >> pages_total >> pages_resident;
  return static_cast<double>(pages_resident) * static_cast<double>(sysconf(_SC_PAGESIZE)) /
         (1024.0 * 1024.0);
}

/// Where the simulated user looks next: mostly table points, sometimes a button, away or off
/// the table.
world::UserTarget randomTarget(std::mt19937_64& rng, const std::vector<std::string>& buttons) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double r = u(rng);
  if (r < 0.6) {
    return world::UserTarget::toward({0.15 + 0.6 * u(rng), -0.35 + 0.7 * u(rng), 0.0});
  }
  if (r < 0.85 && !buttons.empty()) {
    return world::UserTarget::onButton(
        buttons[static_cast<std::size_t>(u(rng) * static_cast<double>(buttons.size())) %
                buttons.size()]);
  }
  if (r < 0.95) return world::UserTarget::lookAway();
  return world::UserTarget::offTable();
}

}  // namespace

int runSoakBench(const BenchOptions& options) {
  const double sim_hours = options.sim_hours > 0.0 ? options.sim_hours : 1.0;
  const double speed = options.speed;  // 0: as fast as possible
  sim::SimSessionOptions o;
  if (options.tree_file) o.tree_file = options.tree_file;
  o.seed = 11;
  sim::SimSession session(o);
  std::vector<std::string> buttons;
  for (const auto& b : session.world().description().keyboard.buttons) buttons.push_back(b.name);
  std::mt19937_64 rng(2024);
  std::uniform_real_distribution<double> hold(1.0, 6.0);

  const Duration total = fromSeconds(sim_hours * 3600.0);
  const Duration warmup = std::min<Duration>(fromSeconds(300.0), total / 4);
  const Timestamp start = session.now();
  Timestamp next_turn = start;
  Timestamp next_sample = start + warmup;
  const SteadyClock wall;
  const Timestamp wall_start = wall.now();
  double rss_warm = 0.0, rss_max = 0.0;
  std::uint64_t restarts = 0;
  std::vector<double> samples;
  std::map<std::string, int> actions;  // action node -> times it started (sampled every 0.1 s)
  std::string last_active;
  while (session.now() - start < total) {
    if (session.now() >= next_turn) {
      session.world().user().turnTo(randomTarget(rng, buttons), session.now());
      next_turn = session.now() + fromSeconds(hold(rng));
    }
    session.advance(std::chrono::milliseconds(100));
    const daemon::DaemonStatus st = session.daemon().status();
    if (st.active != last_active) {
      if (!st.active.empty()) ++actions[st.active];
      last_active = st.active;
    }
    if (st.mode != daemon::DaemonMode::kRunning) {  // a fault or the tree ended: go on
      session.daemon().reset();
      session.daemon().start();
      ++restarts;
    }
    if (session.now() >= next_sample) {
      const double rss = residentMb();
      if (samples.empty()) rss_warm = rss;
      rss_max = std::max(rss_max, rss);
      samples.push_back(rss);
      next_sample += fromSeconds(60.0);
    }
    if (speed > 0.0) {
      const Timestamp due = wall_start + fromSeconds(toSeconds(session.now() - start) / speed);
      const Duration ahead = due - wall.now();
      if (ahead > Duration::zero()) std::this_thread::sleep_for(ahead);
    }
  }
  const double wall_s = toSeconds(wall.now() - wall_start);
  const double rss_end = residentMb();
  const double growth = rss_max - rss_warm;
  const daemon::DaemonStatus st = session.daemon().status();
  std::printf("soak: %.2f simulated hours in %.1f s wall (%.0fx real time)\n", sim_hours, wall_s,
              sim_hours * 3600.0 / wall_s);
  std::printf("  tree ticks %llu, frames %llu, restarts after faults or tree ends %llu\n",
              static_cast<unsigned long long>(st.ticks), static_cast<unsigned long long>(st.frames),
              static_cast<unsigned long long>(restarts));
  std::printf("  actions started:");
  for (const auto& [name, n] : actions) std::printf(" %s %d", name.c_str(), n);
  std::printf("\n  errors reported: %zu (last 20 kept)\n", st.errors.size());
  std::printf(
      "  resident memory after warm-up %.1f MB, max %.1f MB, end %.1f MB: growth %.2f MB "
      "(limit 5 MB)\n",
      rss_warm, rss_max, rss_end, growth);
  if (options.json) {
    nlohmann::json j = {{"bench", "soak"},         {"sim_hours", sim_hours},
                        {"wall_s", wall_s},        {"speed", sim_hours * 3600.0 / wall_s},
                        {"ticks", st.ticks},       {"frames", st.frames},
                        {"restarts", restarts},    {"rss_after_warmup_mb", rss_warm},
                        {"rss_max_mb", rss_max},   {"rss_end_mb", rss_end},
                        {"rss_growth_mb", growth}, {"rss_samples_mb", samples},
                        {"actions", actions}};
    std::cout << j.dump() << "\n";
  }
  return growth <= 5.0 ? 0 : 1;
}

}  // namespace laserbt::apps
