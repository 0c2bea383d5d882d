#pragma once
// Scenario files: a tree, a world (and keyboard layout), a seed and a script of what the
// simulated user does, with expectations. Schema: trees/scenarios/README.md.
//
// Parsing checks everything that can be checked without running: elements, attributes,
// numbers, referenced files, object names (against the world file), button names (against the
// layout), marks used before they are set. Every problem is reported as
// "FILE:LINE: error: message", all of a file's problems at once.

#include <Eigen/Core>

#include <cstdint>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace laserbt::apps::scenario {

/// One problem in a scenario file.
struct ScenarioIssue {
  std::string file;
  int line = 0;
  std::string message;
  /// "FILE:LINE: error: message".
  std::string toString() const;
};

/// An invalid scenario file; what() lists every issue, one per line.
class ScenarioFileError : public std::runtime_error {
 public:
  explicit ScenarioFileError(std::vector<ScenarioIssue> issues);
  const std::vector<ScenarioIssue>& issues() const { return issues_; }

 private:
  std::vector<ScenarioIssue> issues_;
};

/// Where the user points or an expectation measures: an object's top centre, a keyboard
/// button's centre, or a point; plus an offset. All [m, base_link].
struct TargetRef {
  enum class Kind { kObject, kButton, kPoint };
  Kind kind = Kind::kPoint;
  std::string name;                 ///< object or button name
  Eigen::Vector3d point{0, 0, 0};   ///< kPoint [m, base_link]
  Eigen::Vector3d offset{0, 0, 0};  ///< added to the reference point [m, base_link]
  std::string describe() const;     ///< "bread", "button close_gripper", "(0.5, 0.1, 0)"
};

/// One element of the script. Which fields matter depends on `type` (see the README).
struct ScenarioStep {
  enum class Type {
    // what the user or the world does
    kPoint,           ///< <point object|button|point offset for>
    kLookAway,        ///< <look_away for>
    kOffTable,        ///< <off_table for>
    kWait,            ///< <wait for>
    kFreezeCamera,    ///< <freeze_camera/>
    kUnfreezeCamera,  ///< <unfreeze_camera/>
    kDaemon,          ///< <daemon command="start|stop|halt|reset"/>
    kMark,            ///< <mark name/>
    // expectations
    kExpectNear,  ///< <expect_near object|point offset tolerance within axes settled since measure>
    kExpectGripper,   ///< <expect_gripper state object max_opening within>
    kExpectInside,    ///< <expect_inside object container within>
    kExpectStill,     ///< <expect_still for settle tolerance angle_tolerance>
    kExpectMoved,     ///< <expect_moved since direction min max within>
    kExpectTurned,    ///< <expect_turned since object min max within>
    kExpectRan,       ///< <expect_ran node>
    kExpectNeverRan,  ///< <expect_never_ran node>
    kExpectError,     ///< <expect_error kind contains within>
    kExpectNoError,   ///< <expect_no_error kind>
    kExpectMode,      ///< <expect_mode mode within>
    kExpectSpot,      ///< <expect_spot visible within>: the camera sees (or not) a fresh spot
  };
  Type type = Type::kWait;
  int line = 0;
  TargetRef target;                   ///< kPoint, kExpectNear
  double duration_s = 0.0;            ///< `for` [s]: rest after the turn / wait / still
  double within_s = 0.0;              ///< `within` [s]: 0 = must hold at once
  double tolerance_m = 0.02;          ///< kExpectNear [m]; kExpectStill translation bound [m]
  double angle_tolerance_rad = 0.01;  ///< kExpectStill rotation bound [rad]
  double settle_s = 0.0;              ///< kExpectStill: time allowed to come to rest first [s]
  bool planar = false;                ///< kExpectNear axes="xy": horizontal distance only
  bool settled = false;               ///< kExpectNear: the arm must also be at rest
  bool visible = true;                ///< kExpectSpot
  std::string name;                   ///< kMark name; kExpectNear measure name
  std::string since;                  ///< mark the step measures from (empty: the step's start)
  std::string object;     ///< kExpectGripper holding; kExpectInside; kExpectTurned (else the tool)
  std::string container;  ///< kExpectInside
  std::string state;      ///< kExpectGripper: open|closed|holding; kExpectMode mode
  std::string node;       ///< kExpectRan / kExpectNeverRan: path, name or ID
  std::string kind;       ///< kExpectError / kExpectNoError kind ("" = any)
  std::string contains;   ///< kExpectError: text the message must contain
  std::string command;    ///< kDaemon
  Eigen::Vector3d direction{0, 0, 1};  ///< kExpectMoved, unit [base_link]
  std::optional<double> min, max;      ///< kExpectMoved [m] / kExpectTurned [rad]
  std::optional<double> max_opening;   ///< kExpectGripper: jaws at most this open [m]

  bool isExpectation() const { return type >= Type::kExpectNear; }
  /// Human text, e.g. "point at bread for 3.5 s", "expect tool within 0.020 m of bread".
  std::string describe() const;
};

/// A parsed scenario. Paths are absolute.
struct Scenario {
  std::string name;
  std::string description;
  std::filesystem::path file;    ///< the scenario file (empty when parsed from text)
  std::filesystem::path tree;    ///< required
  std::string main_tree;         ///< "" = the tree file's main tree
  std::filesystem::path world;   ///< "" = trees/worlds/reference_world.xml
  std::filesystem::path layout;  ///< "" = the world's layout, else the paper keyboard
  std::uint64_t seed = 1;
  double timeout_s = 600.0;  ///< bound on the whole run [s, simulated]
  std::vector<ScenarioStep> steps;
};

/// Reads and checks a scenario file. Throws ScenarioFileError listing every issue.
Scenario loadScenarioFile(const std::filesystem::path& file);
/// The same from text; relative paths resolve against `base_dir`, `file_name` names it.
Scenario parseScenario(const std::string& xml, const std::string& file_name,
                       const std::filesystem::path& base_dir);
/// Every issue of a file (empty when valid), for `laserbt validate`.
std::vector<ScenarioIssue> validateScenarioFile(const std::filesystem::path& file);

/// Name of the step element ("point", "expect_near", ...).
const char* elementName(ScenarioStep::Type type);

}  // namespace laserbt::apps::scenario

namespace laserbt::apps::scenario {

/// The name of a file's root element ("root", "keyboard", "scenario", "world", ...), with its
/// line; empty when the file cannot be read or is not well-formed XML.
struct RootElement {
  std::string name;
  int line = 0;
};
RootElement rootElementOf(const std::filesystem::path& file);

}  // namespace laserbt::apps::scenario
