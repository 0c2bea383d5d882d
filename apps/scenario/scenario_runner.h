#pragma once
// Runs tree-level scenario tests (trees/scenarios/README.md) on the simulated world: one
// apps::sim::SimSession per scenario, in lockstep on simulated time, with the scenario's
// script driving the simulated user and its expectations checked after every control period.
//
// Used by `laserbt test-tree`, `laserbt demo` and the C++ fixture (tree_fixture.h). The same
// scenario and seed give the same outcome, step for step.

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "core/clock.h"

namespace laserbt::apps::sim {
class SimSession;
}

namespace laserbt::apps::scenario {

struct Scenario;  // scenario_file.h

/// What one script step did.
struct StepOutcome {
  std::size_t index = 0;    ///< 0-based position in the script
  int line = 0;             ///< line of the step's element in the scenario file
  std::string description;  ///< human text, e.g. "point at bread for 3.5 s"
  bool passed = true;       ///< actions always pass; expectations pass when they held
  /// Why it failed, or what was measured ("tool 0.012 m from bread after 9.84 s").
  std::string message;
  Timestamp start{0};  ///< simulated time the step started [ns, world clock]
  Timestamp end{0};    ///< simulated time it ended [ns, world clock]
};

/// A figure a scenario measured (e.g. the reaching task: time to complete, final error).
struct Measurement {
  std::string name;  ///< e.g. "target_1.time"
  double value = 0;  ///< in `unit`
  std::string unit;  ///< "s", "m", "mm", "rad", ...
  int line = 0;      ///< the <measure>/<report> element's line
};

/// The outcome of one scenario.
struct ScenarioResult {
  std::string name;            ///< the scenario's name attribute
  std::filesystem::path file;  ///< empty when run from a parsed Scenario without a file
  bool passed = false;         ///< every step passed, and the final checks
  std::vector<StepOutcome> steps;
  std::vector<Measurement> measurements;
  Duration simulated{0};    ///< simulated time the scenario took [ns]
  double wall_seconds = 0;  ///< wall time it took [s] (reporting only; never used in logic)
};

/// Called as the run goes (all on the caller's thread).
struct ScenarioCallbacks {
  /// A step starts: its index, description and the simulated time.
  std::function<void(std::size_t index, const std::string& description, Timestamp now)>
      step_started;
  /// A step ended (passed or failed).
  std::function<void(const StepOutcome&)> step_finished;
  /// After every control period, with the session (e.g. to sample positions for plots).
  std::function<void(sim::SimSession&)> control_step;
};

/// Options of one run. Defaults: the scenario's own seed, no run log, keep going after a failed
/// step (every step is reported).
struct RunOptions {
  std::filesystem::path run_log;       ///< JSON-lines run log of the session; empty: none
  std::optional<std::uint64_t> seed;   ///< overrides the scenario's seed
  bool stop_at_first_failure = false;  ///< true: the remaining steps are not run (not reported)
  std::ostream* daemon_log = nullptr;  ///< the daemon's log lines also go here (null: none)
  ScenarioCallbacks callbacks;
};

/// Parses, validates and runs one scenario file. Throws ScenarioFileError
/// ("FILE:LINE: error: message", scenario_file.h) for an invalid scenario, and what
/// SimSession's constructor throws for a tree, world or layout that cannot be loaded (messages
/// name the file and line). A failing expectation is not an exception: it is in the result.
ScenarioResult runScenarioFile(const std::filesystem::path& file, const RunOptions& options = {});

/// Same for an already parsed scenario (its paths are absolute after parsing).
ScenarioResult runScenario(const Scenario& scenario, const RunOptions& options = {});

/// "PASS"/"FAIL" line and one line per step, as `laserbt test-tree` prints them.
std::string formatStep(const StepOutcome& step);

}  // namespace laserbt::apps::scenario
