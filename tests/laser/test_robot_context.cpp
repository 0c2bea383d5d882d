#include "tests/laser/test_robot_context.h"

#include <algorithm>
#include <chrono>
#include <stdexcept>

#include "motion/reference_scene.h"
#include "perception/keyboard_layout.h"

#ifndef LASERBT_PAPER_KEYBOARD
#error "LASERBT_PAPER_KEYBOARD (path of trees/keyboards/paper_keyboard.xml) must be defined"
#endif

namespace laserbt::laser::testing {
namespace {

using drivers::sim::world::SimArm;
using drivers::sim::world::SimArmParams;
using drivers::sim::world::SimGripper;
using drivers::sim::world::SimGripperParams;
using drivers::sim::world::SimObjects;
using drivers::sim::world::TableSpec;

constexpr Duration kSubstep = std::chrono::milliseconds(1);

motion::JointVector toJoints(const std::vector<double>& v) {
  motion::JointVector q = motion::JointVector::Zero();
  for (int i = 0; i < motion::kArmDof && i < static_cast<int>(v.size()); ++i) q[i] = v[i];
  return q;
}

SimArmParams armParams(const motion::RobotModel& model, const std::vector<double>& start) {
  SimArmParams p;
  p.info.name = "test_arm";
  p.info.joint_names.clear();
  p.info.min_position.clear();
  p.info.max_position.clear();
  p.info.max_velocity.clear();
  p.info.max_acceleration.clear();
  for (const motion::JointLimits& j : model.armJoints()) {
    p.info.joint_names.push_back(j.name);
    p.info.min_position.push_back(j.lower);
    p.info.max_position.push_back(j.upper);
    p.info.max_velocity.push_back(j.max_velocity);
    p.info.max_acceleration.push_back(j.max_acceleration);
  }
  p.info.velocity_command_timeout = std::chrono::milliseconds(100);
  if (start.empty()) {
    const motion::JointVector home = motion::referenceHomeConfiguration(model);
    p.initial_position.assign(home.data(), home.data() + home.size());
  } else {
    p.initial_position = start;
  }
  return p;
}

}  // namespace

void RecordingFeedback::beep(drivers::BeepKind kind) {
  std::lock_guard lock(mutex_);
  beeps_.push_back(kind);
}
void RecordingFeedback::say(std::string_view word) {
  std::lock_guard lock(mutex_);
  spoken_.emplace_back(word);
}
std::vector<drivers::BeepKind> RecordingFeedback::beeps() const {
  std::lock_guard lock(mutex_);
  return beeps_;
}
std::vector<std::string> RecordingFeedback::spoken() const {
  std::lock_guard lock(mutex_);
  return spoken_;
}

TestRobotContext::TestRobotContext(TestRobotContextParams params)
    : model_(motion::RobotModel::reference()) {
  arm_ = std::make_unique<SimArm>(clock_, armParams(model_, params.initial_position));
  objects_ = std::make_unique<SimObjects>(std::move(params.objects), TableSpec{});
  if (params.with_gripper) {
    gripper_ = std::make_unique<SimGripper>(clock_, SimGripperParams{}, *objects_,
                                            [this] { return toolPose(); });
  }
  if (params.with_feedback) feedback_ = std::make_unique<RecordingFeedback>();
  boxes_ = motion::referenceSceneBoxes();
  named_poses_["home"] = motion::referenceHomeConfiguration(model_);
  layout_ = std::make_shared<const perception::KeyboardLayout>(
      perception::loadKeyboardLayout(LASERBT_PAPER_KEYBOARD));
  control_world_ = makeCollisionWorld();
  controller_ =
      std::make_unique<motion::TwistController>(model_, control_world_.get(), config_.twist);
}

TestRobotContext::~TestRobotContext() = default;

drivers::sim::world::SimGripper& TestRobotContext::simGripper() {
  if (!gripper_) throw std::logic_error("TestRobotContext was built without a gripper");
  return *gripper_;
}

void TestRobotContext::showSpot(const Eigen::Vector3d& p_Base) {
  perception::SpotObservation o;
  o.present = true;
  o.status = perception::SpotStatus::kPresent;
  o.confidence = 1.0;
  o.point = p_Base;
  o.stamp = clock_.now();
  std::lock_guard lock(mutex_);
  o.sequence = ++sequence_;
  o.retractions = retractions_;
  observation_ = o;
}

void TestRobotContext::hideSpot() {
  perception::SpotObservation o;
  o.stamp = clock_.now();
  std::lock_guard lock(mutex_);
  o.sequence = ++sequence_;
  o.retractions = retractions_;
  observation_ = o;
}

void TestRobotContext::retractSpot() {
  {
    std::lock_guard lock(mutex_);
    ++retractions_;
  }
  hideSpot();
}

void TestRobotContext::setObservation(const perception::SpotObservation& observation) {
  std::lock_guard lock(mutex_);
  observation_ = observation;
  sequence_ = std::max(sequence_, observation.sequence);
}

void TestRobotContext::setLayout(std::shared_ptr<const perception::KeyboardLayout> layout) {
  std::lock_guard lock(mutex_);
  layout_ = std::move(layout);
}

void TestRobotContext::addObstacle(const motion::CollisionBox& box) {
  {
    std::lock_guard lock(mutex_);
    boxes_.push_back(box);
  }
  control_world_->addBox(box);
}

void TestRobotContext::setNamedPose(const std::string& name, const motion::JointVector& q) {
  std::lock_guard lock(mutex_);
  named_poses_[name] = q;
}

void TestRobotContext::advance(Duration dt) {
  while (dt > Duration{0}) {
    const Duration step = std::min(dt, kSubstep);
    dt -= step;
    clock_.advance(step);
    const Timestamp now = clock_.now();
    arm_->step(now);
    if (gripper_) gripper_->step(now);
    if (objects_->held() >= 0) objects_->followTool(toolPose());
    controlStep();
  }
}

bool TestRobotContext::freshLocked(Timestamp now) const {
  switch (command_) {
    case CommandKind::kNone:
      return false;
    case CommandKind::kTwist:
      return now - command_stamp_ <= fromSeconds(config_.twist.watchdog_timeout);
    case CommandKind::kJointVelocity:
      return now - command_stamp_ <= arm_->info().velocity_command_timeout;
  }
  return false;
}

void TestRobotContext::controlStep() {
  const Timestamp now = clock_.now();
  std::unique_lock lock(mutex_);
  if (!freshLocked(now)) {
    command_ = CommandKind::kNone;
    if (commanding_) {
      commanding_ = false;
      lock.unlock();
      controller_->clearCommand();
      // Only a motion this loop commanded is stopped: a trajectory sent since then stays.
      if (arm_->activity() == drivers::ArmActivity::kVelocity) arm_->stop();
    }
    return;
  }
  drivers::JointVelocityCommand cmd;
  cmd.stamp = now;
  if (command_ == CommandKind::kJointVelocity) {
    cmd.velocity = joint_velocity_;
    commanding_ = true;
    lock.unlock();
  } else {
    motion::TwistCommand twist = twist_;
    twist.linear *= speed_scale_;
    twist.angular *= speed_scale_;
    const bool starting = !commanding_;
    commanding_ = true;
    lock.unlock();
    // A new jog starts from the arm's current motion (it may have been moved by a trajectory).
    if (starting) controller_->reset(jointVelocities());
    controller_->setCommand(twist);
    const motion::JointVector qd = controller_->step(now, jointPositions()).velocity;
    cmd.velocity.assign(qd.data(), qd.data() + qd.size());
  }
  arm_->commandVelocities(cmd);
}

motion::JointVector TestRobotContext::jointPositions() {
  std::vector<double> q;
  arm_->positions(q);
  return toJoints(q);
}

motion::JointVector TestRobotContext::jointVelocities() {
  drivers::JointState s;
  arm_->readState(s);
  return toJoints(s.velocity);
}

Eigen::Isometry3d TestRobotContext::toolPose() { return model_.toolPose(jointPositions()); }

std::optional<motion::TwistCommand> TestRobotContext::lastTwist() const {
  std::lock_guard lock(mutex_);
  return last_twist_;
}

int TestRobotContext::twistCount() const {
  std::lock_guard lock(mutex_);
  return twist_count_;
}

bool TestRobotContext::commandActive() const {
  std::lock_guard lock(mutex_);
  return freshLocked(clock_.now());
}

int TestRobotContext::clearCount() const {
  std::lock_guard lock(mutex_);
  return clear_count_;
}

std::vector<Failure> TestRobotContext::failures() const {
  std::lock_guard lock(mutex_);
  return failures_;
}

std::vector<std::optional<Eigen::Vector3d>> TestRobotContext::announcedTargets() const {
  std::lock_guard lock(mutex_);
  return announced_;
}

perception::SpotObservation TestRobotContext::latestObservation() const {
  std::lock_guard lock(mutex_);
  return observation_;
}

std::shared_ptr<const perception::KeyboardLayout> TestRobotContext::keyboardLayout() const {
  std::lock_guard lock(mutex_);
  return layout_;
}

std::unique_ptr<motion::CollisionWorld> TestRobotContext::makeCollisionWorld() const {
  auto world = std::make_unique<motion::CollisionWorld>(model_, config_.collision);
  std::lock_guard lock(mutex_);
  for (const motion::CollisionBox& box : boxes_) world->addBox(box);
  return world;
}

std::optional<motion::JointVector> TestRobotContext::namedPose(const std::string& name) const {
  std::lock_guard lock(mutex_);
  const auto it = named_poses_.find(name);
  if (it == named_poses_.end()) return std::nullopt;
  return it->second;
}

std::vector<std::string> TestRobotContext::namedPoseNames() const {
  std::lock_guard lock(mutex_);
  std::vector<std::string> names;
  for (const auto& [name, q] : named_poses_) names.push_back(name);
  return names;
}

double TestRobotContext::speedScale() const {
  std::lock_guard lock(mutex_);
  return speed_scale_;
}

void TestRobotContext::setSpeedScale(double scale) {
  if (!(scale > 0.0 && scale <= 1.0)) {
    throw std::invalid_argument("speed scale must be in (0, 1], not " + std::to_string(scale));
  }
  std::lock_guard lock(mutex_);
  speed_scale_ = scale;
}

void TestRobotContext::commandJointVelocity(const std::vector<double>& velocity) {
  std::lock_guard lock(mutex_);
  command_ = CommandKind::kJointVelocity;
  joint_velocity_ = velocity;
  command_stamp_ = clock_.now();
}

void TestRobotContext::commandTwist(const motion::TwistCommand& twist) {
  std::lock_guard lock(mutex_);
  command_ = CommandKind::kTwist;
  twist_ = twist;
  twist_.stamp = clock_.now();
  command_stamp_ = twist_.stamp;
  last_twist_ = twist_;
  ++twist_count_;
}

void TestRobotContext::clearCommand() {
  std::lock_guard lock(mutex_);
  command_ = CommandKind::kNone;
  ++clear_count_;
}

void TestRobotContext::announceTarget(const std::optional<Eigen::Vector3d>& p_BaseTarget) {
  std::lock_guard lock(mutex_);
  announced_.push_back(p_BaseTarget);
}

void TestRobotContext::reportFailure(const std::string& kind, const std::string& node_path,
                                     const std::string& message) {
  std::lock_guard lock(mutex_);
  failures_.push_back({kind, node_path, message});
}

}  // namespace laserbt::laser::testing
