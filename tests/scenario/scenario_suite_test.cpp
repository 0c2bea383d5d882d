// Every scenario file shipped in trees/scenarios/ runs and passes: one test per file.

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include "apps/scenario/scenario_file.h"
#include "apps/scenario/scenario_runner.h"

namespace laserbt::apps::scenario {
namespace {

namespace fs = std::filesystem;

std::vector<std::string> shippedScenarios() {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(fs::path(LASERBT_TREES_DIR) / "scenarios")) {
    if (e.path().extension() == ".xml") names.push_back(e.path().stem().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

class ShippedScenario : public ::testing::TestWithParam<std::string> {};

TEST_P(ShippedScenario, Passes) {
  const fs::path file = fs::path(LASERBT_TREES_DIR) / "scenarios" / (GetParam() + ".xml");
  const ScenarioResult r = runScenarioFile(file);
  for (const StepOutcome& s : r.steps) {
    if (!s.passed) ADD_FAILURE() << file.string() << ":" << s.line << ": " << formatStep(s);
  }
  EXPECT_TRUE(r.passed);
  EXPECT_FALSE(r.steps.empty());
  for (const Measurement& m : r.measurements) {
    std::cout << "  " << GetParam() << " measured " << m.name << " = " << m.value << " " << m.unit
              << "\n";
  }
}

INSTANTIATE_TEST_SUITE_P(Trees, ShippedScenario, ::testing::ValuesIn(shippedScenarios()),
                         [](const auto& info) {
                           std::string n = info.param;
                           for (char& c : n) {
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           }
                           return n;
                         });

}  // namespace
}  // namespace laserbt::apps::scenario
