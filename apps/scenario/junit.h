#pragma once
// JUnit XML for scenario results (what CI dashboards read): one <testsuite> per scenario file,
// one <testcase> per step; a failed expectation is a <failure> with its message.

#include <filesystem>
#include <string>
#include <vector>

#include "apps/scenario/scenario_runner.h"

namespace laserbt::apps::scenario {

/// A scenario that could not be run (invalid file): reported as an <error> test case.
struct ScenarioSetupError {
  std::filesystem::path file;
  std::string message;  ///< "FILE:LINE: error: ..." lines
};

/// The document as text. Times: simulated seconds per step; the suite's `time` is wall time.
std::string toJUnitXml(const std::vector<ScenarioResult>& results,
                       const std::vector<ScenarioSetupError>& errors = {});

/// Writes it; throws std::runtime_error naming the file when it cannot be written.
void writeJUnitXml(const std::filesystem::path& out, const std::vector<ScenarioResult>& results,
                   const std::vector<ScenarioSetupError>& errors = {});

}  // namespace laserbt::apps::scenario
