#pragma once
// The scenario machinery for tests written in C++: load a tree and a world, script the simulated
// user, step simulated time, assert. `laserbt test-tree` runs scenario files through the same
// class, so a step means the same in a file and in code.
//
//   TreeFixture f({.tree = trees / "laser_interface.xml"});
//   f.point("bread", 3.5);                     // turn to the bread's top, rest there 3.5 s
//   EXPECT_TRUE(f.run(within(near("bread", 0.03), 15)).passed);
//
// Time: everything runs on the session's simulated clock; a 30 s script takes well under a
// second of wall time in fast spot mode.

#include <Eigen/Geometry>

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <ostream>
#include <string>
#include <vector>

#include "apps/scenario/scenario_file.h"
#include "apps/scenario/scenario_runner.h"
#include "drivers/types.h"

namespace laserbt::apps::scenario {

/// What the fixture runs. Defaults: the reference world, its keyboard, seed 1.
struct FixtureOptions {
  std::filesystem::path tree;    ///< required
  std::filesystem::path world;   ///< empty: trees/worlds/reference_world.xml
  std::filesystem::path layout;  ///< empty: the world's layout, else the paper keyboard
  std::string main_tree;         ///< empty: the tree file's main tree
  std::uint64_t seed = 1;
  double timeout_s = 600.0;            ///< simulated time after which every step fails [s]
  std::filesystem::path run_log;       ///< JSON-lines run log; empty: none
  std::ostream* daemon_log = nullptr;  ///< the daemon's log lines also go here (null: none)
  /// After every control period.
  std::function<void(sim::SimSession&)> control_step;
};

class TreeFixture {
 public:
  /// Starts the session (the tree ticking). Throws what SimSession's constructor throws.
  explicit TreeFixture(FixtureOptions options);
  ~TreeFixture();
  TreeFixture(const TreeFixture&) = delete;
  TreeFixture& operator=(const TreeFixture&) = delete;

  /// Runs one scenario step (an action or an expectation) as a scenario file would.
  /// A <mark>'s name is usable by later steps; a step naming an unknown mark or node fails
  /// with a message saying so.
  StepOutcome run(const ScenarioStep& step);

  // ---- the user's actions (turn, then rest `for_s` seconds) ----
  StepOutcome point(const std::string& object, double for_s,
                    const Eigen::Vector3d& offset = Eigen::Vector3d::Zero());
  StepOutcome pointAt(const Eigen::Vector3d& p_Base, double for_s);
  StepOutcome press(const std::string& button, double for_s);
  StepOutcome lookAway(double for_s = 0.0);
  StepOutcome offTable(double for_s = 0.0);
  void advance(double seconds);

  // ---- read-outs ----
  sim::SimSession& session();
  Timestamp now() const;
  Eigen::Isometry3d toolPose() const;  ///< [base_link]
  /// Rotation of the tool about its own z axis accumulated since the start [rad] (unwrapped).
  double toolYaw() const;
  /// Whether a node matching `ref` (path, name or ID) was seen active (not IDLE) at a control
  /// period. A node that starts and ends within one tick whose parent also ends in that tick
  /// may not be seen.
  bool ran(const std::string& ref) const;
  /// Paths and IDs of the tree's nodes.
  std::vector<std::pair<std::string, std::string>> nodes() const;
  /// Figures measured by expect_near steps with a `measure` name.
  const std::vector<Measurement>& measurements() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// ---- building steps in code ----
ScenarioStep near(const std::string& object, double tolerance_m);
ScenarioStep nearPoint(const Eigen::Vector3d& p_Base, double tolerance_m);
ScenarioStep gripperIs(const std::string& state, const std::string& object = "");
ScenarioStep inside(const std::string& object, const std::string& container);
ScenarioStep still(double for_s, double settle_s = 0.0);
ScenarioStep neverRan(const std::string& node);
ScenarioStep ranNode(const std::string& node);
ScenarioStep mark(const std::string& name);
/// `within` for expectations built above: `within(near("bread", 0.03), 15)`.
ScenarioStep within(ScenarioStep step, double seconds);

}  // namespace laserbt::apps::scenario
