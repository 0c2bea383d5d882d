#include "apps/sim/sim_session.h"

#include <atomic>
#include <cmath>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "apps/daemon/perception_processor.h"
#include "apps/registry.h"
#include "motion/reference_scene.h"
#include "motion/robot_model.h"
#include "perception/spot_smoother.h"

namespace laserbt::apps::sim {

namespace world = drivers::sim::world;

std::filesystem::path shippedTreesDirectory() { return LASERBT_TREES_DIR; }

void setArmLimits(const motion::RobotModel& model, drivers::ArmInfo& info) {
  info.joint_names.clear();
  info.min_position.clear();
  info.max_position.clear();
  info.max_velocity.clear();
  info.max_acceleration.clear();
  for (const motion::JointLimits& j : model.armJoints()) {
    info.joint_names.push_back(j.name);
    info.min_position.push_back(j.lower);
    info.max_position.push_back(j.upper);
    info.max_velocity.push_back(j.max_velocity);
    info.max_acceleration.push_back(j.max_acceleration);
  }
}

namespace {

/// The world's link shapes and tool pose from the motion layer's model (the world knows no
/// kinematics of its own).
world::ArmGeometryFn geometryFrom(const motion::RobotModel& model) {
  auto poses = std::make_shared<std::vector<Eigen::Isometry3d>>();
  return [&model, poses](const std::vector<double>& q_in, world::ArmGeometry& out) {
    motion::JointVector q = motion::JointVector::Zero();
    for (int i = 0; i < motion::kArmDof && i < static_cast<int>(q_in.size()); ++i) {
      q[i] = q_in[static_cast<std::size_t>(i)];
    }
    const double gripper = model.hasGripper() ? model.gripperJoint().upper : 0.0;
    model.linkPoses(q, gripper, *poses);
    out.X_BaseTool = (*poses)[static_cast<std::size_t>(model.toolLink())];
    const auto& capsules = model.collisionCapsules();
    out.links.resize(capsules.size());
    for (std::size_t i = 0; i < capsules.size(); ++i) {
      const motion::LinkCapsule& c = capsules[i];
      const Eigen::Isometry3d& X_BaseLink = (*poses)[static_cast<std::size_t>(c.link)];
      const Eigen::Vector3d a = X_BaseLink * c.a;
      const Eigen::Vector3d b = X_BaseLink * c.b;
      world::LinkCapsule& cap = out.links[i];
      cap.name = model.linkNames()[static_cast<std::size_t>(c.link)];
      cap.radius = c.radius;
      cap.length = (b - a).norm();
      const Eigen::Vector3d z =
          cap.length > 1e-9 ? Eigen::Vector3d((b - a) / cap.length) : Eigen::Vector3d::UnitZ();
      cap.X_BaseLink = Eigen::Isometry3d::Identity();
      cap.X_BaseLink.linear() =
          Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), z).toRotationMatrix();
      cap.X_BaseLink.translation() = 0.5 * (a + b);
    }
  };
}

// ---- the daemon's devices: thin forwards to the world's, which the world owns ----

class ArmForward final : public drivers::Arm {
 public:
  explicit ArmForward(drivers::Arm& arm) : arm_(arm) {}
  drivers::ArmInfo info() const override { return arm_.info(); }
  void readState(drivers::JointState& out) override { arm_.readState(out); }
  drivers::CommandStatus commandPositions(const drivers::JointPositionCommand& c) override {
    return arm_.commandPositions(c);
  }
  drivers::CommandStatus commandVelocities(const drivers::JointVelocityCommand& c) override {
    return arm_.commandVelocities(c);
  }
  drivers::CommandStatus commandTrajectory(const drivers::JointTrajectory& t) override {
    return arm_.commandTrajectory(t);
  }
  void stop() override { arm_.stop(); }
  drivers::ArmActivity activity() override { return arm_.activity(); }
  drivers::Fault fault() override { return arm_.fault(); }
  drivers::CommandStatus clearFault() override { return arm_.clearFault(); }

 private:
  drivers::Arm& arm_;
};

class GripperForward final : public drivers::Gripper {
 public:
  explicit GripperForward(drivers::Gripper& g) : g_(g) {}
  drivers::GripperInfo info() const override { return g_.info(); }
  drivers::CommandStatus open() override { return g_.open(); }
  drivers::CommandStatus close(double effort) override { return g_.close(effort); }
  drivers::GripperState state() override { return g_.state(); }
  drivers::Fault fault() override { return g_.fault(); }
  drivers::CommandStatus clearFault() override { return g_.clearFault(); }

 private:
  drivers::Gripper& g_;
};

class CameraForward final : public drivers::Camera {
 public:
  explicit CameraForward(drivers::Camera& c) : c_(c) {}
  std::optional<drivers::RgbdFrame> grab(Duration timeout) override { return c_.grab(timeout); }
  drivers::CameraInfo info() const override { return c_.info(); }

 private:
  drivers::Camera& c_;
};

/// Fast spot mode: one image-less frame per spot sample of the world (same stamp and sequence),
/// so the daemon's camera supervision sees frames arrive and stop as with a real camera. The
/// sample itself is handed to SampleProcessor through `last`.
class SampleCamera final : public drivers::Camera {
 public:
  struct Shared {
    std::mutex mutex;
    world::SpotSample last;
  };
  SampleCamera(world::SimWorld& w, std::shared_ptr<Shared> shared)
      : world_(w), shared_(std::move(shared)) {}

  std::optional<drivers::RgbdFrame> grab(Duration) override {
    if (world_.camera().frozen()) return std::nullopt;
    const world::SpotSample s = world_.latestSpot();
    if (s.sequence == 0 || s.sequence == sent_) return std::nullopt;
    sent_ = s.sequence;
    {
      std::lock_guard lock(shared_->mutex);
      shared_->last = s;
    }
    drivers::RgbdFrame frame;
    frame.intrinsics = world_.cameraParams().intrinsics;
    frame.stamp = s.stamp;
    frame.sequence = s.sequence;
    return frame;
  }
  drivers::CameraInfo info() const override { return world_.camera().info(); }

 private:
  world::SimWorld& world_;
  std::shared_ptr<Shared> shared_;
  std::uint64_t sent_ = 0;
};

/// Fast spot mode: the world's noisy spot sample through the perception smoother.
class SampleProcessor final : public daemon::FrameProcessor {
 public:
  explicit SampleProcessor(std::shared_ptr<SampleCamera::Shared> shared)
      : shared_(std::move(shared)) {}
  perception::SpotObservation process(const drivers::RgbdFrame& frame) override {
    world::SpotSample s;
    {
      std::lock_guard lock(shared_->mutex);
      s = shared_->last;
    }
    perception::SpotObservation obs;
    obs.stamp = frame.stamp;
    obs.sequence = frame.sequence;
    if (!s.visible || s.sequence != frame.sequence) {
      obs.status = perception::SpotStatus::kNoSpot;
      return obs;
    }
    obs.status = perception::SpotStatus::kPresent;
    obs.present = true;
    obs.pixel = s.pixel;
    obs.confidence = 1.0;
    obs.point = smoother_.update(s.point, s.stamp);
    return obs;
  }

 private:
  std::shared_ptr<SampleCamera::Shared> shared_;
  perception::SpotSmoother smoother_;
};

std::filesystem::path orDefault(const std::filesystem::path& p, const char* shipped) {
  return p.empty() ? shippedTreesDirectory() / shipped : p;
}

}  // namespace

struct SimSession::Impl {
  SimSessionOptions options;
  motion::RobotModel model = motion::RobotModel::reference();
  std::unique_ptr<world::SimWorld> world;
  std::shared_ptr<SampleCamera::Shared> sample_shared = std::make_shared<SampleCamera::Shared>();
  std::unique_ptr<daemon::Daemon> daemon;
  Duration control_period{0};
  Duration tree_period{0};
  Timestamp last_tick{0};
  bool ticked = false;

  std::thread realtime;
  std::atomic<bool> realtime_stop{false};

  void stepOnce() {
    world->step(control_period);
    const Timestamp now = world->clock().now();
    const bool fresh = daemon->stepCamera();
    if (fresh || !ticked || now - last_tick >= tree_period) {
      daemon->stepTree();
      last_tick = now;
      ticked = true;
    }
    daemon->stepControl();
    if (options.on_step) options.on_step();
  }
};

SimSession::SimSession(SimSessionOptions options) : impl_(std::make_unique<Impl>()) {
  Impl& d = *impl_;
  d.options = std::move(options);
  const std::filesystem::path world_file =
      orDefault(d.options.world_file, "worlds/reference_world.xml");
  const std::filesystem::path tree_file = orDefault(d.options.tree_file, "laser_interface.xml");
  world::WorldDescription description = world::loadWorldFile(world_file.string());
  // The world's own keyboard layout unless one is given, so the nodes and the simulated user
  // agree on where the buttons are.
  std::filesystem::path layout_file = d.options.keyboard_layout;
  if (layout_file.empty() && !description.keyboard.layout_path.empty()) {
    layout_file = description.keyboard.layout_path;
  }
  if (layout_file.empty()) layout_file = shippedTreesDirectory() / "keyboards/paper_keyboard.xml";
  if (!(d.options.rates.control_hz > 0.0) || !(d.options.rates.tree_hz > 0.0)) {
    throw std::invalid_argument("control_hz and tree_hz must be positive");
  }
  d.control_period = fromSeconds(1.0 / d.options.rates.control_hz);
  d.tree_period = fromSeconds(1.0 / d.options.rates.tree_hz);

  world::SimWorldParams params = world::paramsFromWorld(description);
  params.mode = d.options.spot_mode;
  params.seed = d.options.seed;
  daemon::RobotSetup robot = daemon::robotSetupOnReferenceTable(d.model);
  const motion::JointVector home = robot.named_poses.at("home");
  drivers::ArmInfo& info = params.arm.info;
  info.name = "sim:arm";
  setArmLimits(d.model, info);
  info.velocity_command_timeout = d.options.rates.command_timeout;
  if (params.arm.initial_position.empty()) {
    params.arm.initial_position.assign(home.data(), home.data() + motion::kArmDof);
  }
  d.world =
      std::make_unique<world::SimWorld>(std::move(description), params, geometryFrom(d.model));

  daemon::DeviceSet devices;
  devices.arm = std::make_unique<ArmForward>(d.world->arm());
  devices.gripper = std::make_unique<GripperForward>(d.world->gripper());
  daemon::DaemonOptions dopts;
  dopts.log_stream = d.options.log_stream;
  if (d.options.spot_mode == world::SpotMode::kFast) {
    devices.camera = std::make_unique<SampleCamera>(*d.world, d.sample_shared);
    dopts.processor = std::make_unique<SampleProcessor>(d.sample_shared);
  } else {
    devices.camera = std::make_unique<CameraForward>(d.world->camera());
    const daemon::DaemonConfig defaults;
    dopts.processor = daemon::makePerceptionProcessor(
        d.options.detector.value_or(defaults.detector), d.world->cameraParams().X_BaseCamera,
        d.options.spot_path.value_or(daemon::spotPathParams(defaults)));
  }
  dopts.robot = std::move(robot);
  dopts.include_roots.push_back(shippedTreesDirectory());

  daemon::DaemonConfig config;
  config.tree_file = tree_file;
  config.main_tree = d.options.main_tree;
  config.keyboard_layout = layout_file;
  config.file = d.options.config_file;
  config.run_log = d.options.run_log;
  config.record = d.options.record;
  config.rates = d.options.rates;
  config.autostart = d.options.autostart;
  config.api.enabled = false;
  d.daemon = std::make_unique<daemon::Daemon>(
      std::move(config), std::move(devices), d.world->clock(),
      [](daemon::RobotContext& context) { return makeRegistry(&context); }, std::move(dopts));
}

SimSession::~SimSession() {
  stopRealtime();
  impl_->daemon.reset();  // stops the arm through the world's devices, which outlive it
}

void SimSession::advance(Duration dt) {
  Impl& d = *impl_;
  if (d.realtime.joinable())
    throw std::logic_error("SimSession::advance while running in real time");
  const auto steps = (dt.count() + d.control_period.count() - 1) / d.control_period.count();
  for (std::int64_t i = 0; i < steps; ++i) d.stepOnce();
}

bool SimSession::advanceUntil(const std::function<bool()>& done, Duration timeout) {
  Impl& d = *impl_;
  if (d.realtime.joinable())
    throw std::logic_error("SimSession::advance while running in real time");
  const Timestamp end = now() + timeout;
  while (now() < end) {
    d.stepOnce();
    if (done()) return true;
  }
  return false;
}

Timestamp SimSession::now() const { return impl_->world->clock().now(); }
Duration SimSession::controlPeriod() const { return impl_->control_period; }
drivers::sim::world::SimWorld& SimSession::world() { return *impl_->world; }
daemon::Daemon& SimSession::daemon() { return *impl_->daemon; }
const motion::RobotModel& SimSession::robotModel() const { return impl_->model; }

void SimSession::startRealtime() {
  Impl& d = *impl_;
  if (d.realtime.joinable()) throw std::logic_error("SimSession::startRealtime: already running");
  d.realtime_stop = false;
  // The world steps in 1 ms slices of simulated time; the daemon's own threads read its clock.
  const Duration slice = std::chrono::milliseconds(1);
  d.realtime = std::thread([&d, slice] {
    SteadyClock wall;
    const Timestamp wall_start = wall.now();
    const Timestamp sim_start = d.world->clock().now();
    while (!d.realtime_stop.load()) {
      d.world->step(slice);
      const Duration sim_elapsed = d.world->clock().now() - sim_start;
      const Timestamp wall_due = wall_start + sim_elapsed;
      const Duration ahead = wall_due - wall.now();
      if (ahead > Duration::zero()) std::this_thread::sleep_for(ahead);
    }
  });
  d.daemon->startThreads();
}

void SimSession::stopRealtime() {
  Impl& d = *impl_;
  if (!d.realtime.joinable()) return;
  d.daemon->stopThreads();
  d.realtime_stop = true;
  d.realtime.join();
}

}  // namespace laserbt::apps::sim
