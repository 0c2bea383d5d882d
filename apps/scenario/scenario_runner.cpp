#include "apps/scenario/scenario_runner.h"

#include <iomanip>
#include <set>
#include <sstream>

#include "apps/scenario/scenario_file.h"
#include "apps/scenario/tree_fixture.h"

namespace laserbt::apps::scenario {

ScenarioResult runScenario(const Scenario& scenario, const RunOptions& options) {
  const SteadyClock wall;  // reporting only: how long the run took
  const Timestamp wall_start = wall.now();
  FixtureOptions fo;
  fo.tree = scenario.tree;
  fo.world = scenario.world;
  fo.layout = scenario.layout;
  fo.main_tree = scenario.main_tree;
  fo.seed = options.seed.value_or(scenario.seed);
  fo.timeout_s = scenario.timeout_s;
  fo.run_log = options.run_log;
  fo.daemon_log = options.daemon_log;
  fo.control_step = options.callbacks.control_step;
  TreeFixture fixture(std::move(fo));

  // A node name that matches nothing would make "never ran" pass vacuously: a setup mistake.
  const auto nodes = fixture.nodes();
  std::vector<ScenarioIssue> issues;
  for (const ScenarioStep& s : scenario.steps) {
    if (s.type != ScenarioStep::Type::kExpectRan && s.type != ScenarioStep::Type::kExpectNeverRan)
      continue;
    bool found = false;
    std::string ids;
    std::set<std::string> seen;
    for (const auto& [path, id] : nodes) {
      const auto slash = path.rfind('/');
      found = found || path == s.node || id == s.node ||
              (slash != std::string::npos && path.substr(slash + 1) == s.node);
      if (seen.insert(id).second) ids += (ids.empty() ? "" : ", ") + id;
    }
    if (!found) {
      issues.push_back({scenario.file.string(), s.line,
                        "no node of the tree matches '" + s.node +
                            "' (a path, a name or a node ID); node IDs in the tree: " + ids});
    }
  }
  if (!issues.empty()) throw ScenarioFileError(std::move(issues));

  ScenarioResult result;
  result.name = scenario.name;
  result.file = scenario.file;
  result.passed = true;
  const Timestamp start = fixture.now();
  for (std::size_t i = 0; i < scenario.steps.size(); ++i) {
    const ScenarioStep& step = scenario.steps[i];
    if (options.callbacks.step_started) {
      options.callbacks.step_started(i, step.describe(), fixture.now());
    }
    StepOutcome out = fixture.run(step);
    out.index = i;
    result.passed = result.passed && out.passed;
    if (options.callbacks.step_finished) options.callbacks.step_finished(out);
    result.steps.push_back(std::move(out));
    if (!result.steps.back().passed && options.stop_at_first_failure) break;
  }
  result.measurements = fixture.measurements();
  result.simulated = fixture.now() - start;
  result.wall_seconds = toSeconds(wall.now() - wall_start);
  return result;
}

ScenarioResult runScenarioFile(const std::filesystem::path& file, const RunOptions& options) {
  return runScenario(loadScenarioFile(file), options);
}

std::string formatStep(const StepOutcome& step) {
  std::ostringstream s;
  s << (step.passed ? "  ok   " : "  FAIL ") << std::fixed << std::setprecision(2) << std::setw(7)
    << toSeconds(step.start) << " s  " << step.description;
  if (!step.message.empty()) s << "  -- " << step.message;
  return s.str();
}

}  // namespace laserbt::apps::scenario
