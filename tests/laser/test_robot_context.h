#pragma once
// A RobotContext for unit tests of the laser nodes: the reference arm as a simulated arm and
// gripper on a ManualClock, the reference collision scene, the paper keyboard layout, and a
// control loop that runs only when the test calls advance(). Everything a node reports
// (failures, announced targets, twist commands) is recorded for the test to check.
//
// Frames and units: base_link, metres, radians, seconds (Duration for clock steps).
// Single-threaded use (the test's thread); a mutex still guards the shared state, as the
// RobotContext contract asks.

#include <Eigen/Geometry>

#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "bt_nodes/laser/robot_context.h"
#include "core/clock.h"
#include "drivers/sim/world/sim_arm.h"
#include "drivers/sim/world/sim_gripper.h"
#include "drivers/sim/world/sim_objects.h"
#include "motion/collision_world.h"
#include "motion/twist_controller.h"

namespace laserbt::laser::testing {

/// One RobotContext::reportFailure call.
struct Failure {
  std::string kind;
  std::string node;  ///< the reporting node's path
  std::string message;
};

/// Feedback device that remembers what it was asked to do.
class RecordingFeedback final : public drivers::Feedback {
 public:
  void beep(drivers::BeepKind kind) override;
  void say(std::string_view word) override;
  std::vector<drivers::BeepKind> beeps() const;
  std::vector<std::string> spoken() const;

 private:
  mutable std::mutex mutex_;
  std::vector<drivers::BeepKind> beeps_;
  std::vector<std::string> spoken_;
};

struct TestRobotContextParams {
  /// Movable objects the gripper may close on (base_link); empty: nothing to grasp.
  std::vector<drivers::sim::world::WorldObject> objects;
  bool with_gripper = true;   ///< false: gripper() returns null
  bool with_feedback = true;  ///< false: feedback() returns null
  /// Arm start [rad]; empty: motion::referenceHomeConfiguration of the reference arm.
  std::vector<double> initial_position;
};

class TestRobotContext final : public RobotContext {
 public:
  explicit TestRobotContext(TestRobotContextParams params = {});
  ~TestRobotContext() override;

  // ---- test controls ----
  ManualClock& manualClock() { return clock_; }
  drivers::sim::world::SimArm& simArm() { return *arm_; }
  /// Throws std::logic_error when built without a gripper.
  drivers::sim::world::SimGripper& simGripper();
  drivers::sim::world::SimObjects& simObjects() { return *objects_; }
  RecordingFeedback* recordingFeedback() { return feedback_.get(); }

  /// Publishes a spot at p_Base [m, base_link], stamped now, with the next sequence number.
  void showSpot(const Eigen::Vector3d& p_Base);
  /// Publishes "no spot", stamped now, with the next sequence number.
  void hideSpot();
  /// What the spot pipeline publishes when the spot it followed turns out to be a steady
  /// light: "no spot", stamped now, with the retraction count one higher (showSpot and hideSpot
  /// carry the count from then on).
  void retractSpot();
  /// Publishes `observation` as it is (stamp and sequence included).
  void setObservation(const perception::SpotObservation& observation);
  void setLayout(std::shared_ptr<const perception::KeyboardLayout> layout);
  /// Adds a static obstacle for makeCollisionWorld() and the twist controller.
  void addObstacle(const motion::CollisionBox& box);
  void setNamedPose(const std::string& name, const motion::JointVector& q);

  /// Advances the clock by `dt` in 1 ms sub-steps; each sub-step runs the control loop (the
  /// twist controller on a fresh twist command, a fresh joint velocity command forwarded, the
  /// arm stopped once when a command expires or is cleared) and steps the arm, the gripper and
  /// a held object.
  void advance(Duration dt);

  /// Joint positions now [rad].
  motion::JointVector jointPositions();
  /// Joint velocities now [rad/s].
  motion::JointVector jointVelocities();
  /// X_BaseTool now, from the model's forward kinematics of the arm's positions.
  Eigen::Isometry3d toolPose();

  // ---- records ----
  /// The last twist given to commandTwist (kept after clearCommand), nullopt before any.
  std::optional<motion::TwistCommand> lastTwist() const;
  /// How many times commandTwist was called.
  int twistCount() const;
  /// True while a twist or joint velocity command is in force (given, not cleared, not
  /// older than its timeout).
  bool commandActive() const;
  int clearCount() const;
  std::vector<Failure> failures() const;
  std::vector<std::optional<Eigen::Vector3d>> announcedTargets() const;

  // ---- RobotContext ----
  perception::SpotObservation latestObservation() const override;
  std::shared_ptr<const perception::KeyboardLayout> keyboardLayout() const override;
  const motion::RobotModel& robotModel() const override { return model_; }
  const motion::MotionConfig& motionConfig() const override { return config_; }
  std::unique_ptr<motion::CollisionWorld> makeCollisionWorld() const override;
  std::optional<motion::JointVector> namedPose(const std::string& name) const override;
  std::vector<std::string> namedPoseNames() const override;
  double speedScale() const override;
  void setSpeedScale(double scale) override;
  void commandJointVelocity(const std::vector<double>& velocity) override;
  void commandTwist(const motion::TwistCommand& twist) override;
  void clearCommand() override;
  drivers::Arm& arm() override { return *arm_; }
  drivers::Gripper* gripper() override { return gripper_.get(); }
  drivers::Feedback* feedback() override { return feedback_.get(); }
  const Clock& clock() const override { return clock_; }
  void announceTarget(const std::optional<Eigen::Vector3d>& p_BaseTarget) override;
  void reportFailure(const std::string& kind, const std::string& node_path,
                     const std::string& message) override;

 private:
  enum class CommandKind { kNone, kTwist, kJointVelocity };
  void controlStep();
  bool freshLocked(Timestamp now) const;

  ManualClock clock_;
  motion::RobotModel model_;
  motion::MotionConfig config_;
  std::unique_ptr<drivers::sim::world::SimArm> arm_;
  std::unique_ptr<drivers::sim::world::SimObjects> objects_;
  std::unique_ptr<drivers::sim::world::SimGripper> gripper_;
  std::unique_ptr<RecordingFeedback> feedback_;
  std::unique_ptr<motion::CollisionWorld> control_world_;  // the control loop's own copy
  std::unique_ptr<motion::TwistController> controller_;

  mutable std::mutex mutex_;
  std::vector<motion::CollisionBox> boxes_;
  std::map<std::string, motion::JointVector> named_poses_;
  perception::SpotObservation observation_;
  std::uint64_t sequence_ = 0;
  std::uint32_t retractions_ = 0;
  std::shared_ptr<const perception::KeyboardLayout> layout_;
  double speed_scale_ = 1.0;
  CommandKind command_ = CommandKind::kNone;
  motion::TwistCommand twist_;
  std::vector<double> joint_velocity_;
  Timestamp command_stamp_{0};
  bool commanding_ = false;  // the control loop sent velocities since the last stop
  std::optional<motion::TwistCommand> last_twist_;
  int twist_count_ = 0;
  int clear_count_ = 0;
  std::vector<Failure> failures_;
  std::vector<std::optional<Eigen::Vector3d>> announced_;
};

}  // namespace laserbt::laser::testing
