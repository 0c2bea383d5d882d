// `laserbt test-tree SCENARIO... [--junit OUT.xml] [--json] [--seed N] [--run-log FILE]`: runs
// tree-level scenario tests (trees/scenarios/README.md) on the simulated world, on simulated
// time, printing every step and its outcome as it goes.
// Exit: 0 every scenario passed, 1 one failed, 2 one could not be run (invalid file, a tree,
// world or layout that does not load) or the JUnit file could not be written.

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <cmath>
#include <iomanip>
#include <iostream>
#include <map>
#include <sstream>

#include "apps/commands.h"
#include "apps/scenario/junit.h"
#include "apps/scenario/scenario_file.h"
#include "apps/scenario/scenario_runner.h"

namespace laserbt::apps {
namespace {

namespace sc = scenario;

struct TestTreeOptions {
  std::vector<std::string> files;
  std::string junit;
  std::string run_log;
  std::optional<std::uint64_t> seed;
  bool json = false;
  bool daemon_log = false;
};

std::string fixed(double v, int precision) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(precision) << v;
  return s.str();
}

/// "target_1.time" -> "time": figures of several targets averaged per kind ("total.*" apart).
void printMeasurements(const sc::ScenarioResult& r, std::ostream& out) {
  if (r.measurements.empty()) return;
  std::map<std::string, std::vector<double>> by_kind;
  std::map<std::string, std::string> units;
  for (const auto& m : r.measurements) {
    out << "  measured " << m.name << " = " << fixed(m.value, m.unit == "mm" ? 1 : 2) << " "
        << m.unit << "\n";
    const auto dot = m.name.rfind('.');
    if (m.name.rfind("total.", 0) == 0) continue;  // the whole task, not one of several targets
    const std::string kind = dot == std::string::npos ? m.name : m.name.substr(dot + 1);
    by_kind[kind].push_back(m.value);
    units[kind] = m.unit;
  }
  for (const auto& [kind, values] : by_kind) {
    if (values.size() < 2) continue;
    double mean = 0;
    for (double v : values) mean += v / static_cast<double>(values.size());
    double var = 0;
    for (double v : values) var += (v - mean) * (v - mean) / static_cast<double>(values.size() - 1);
    out << "  mean " << kind << " over " << values.size() << " = " << fixed(mean, 2) << " +- "
        << fixed(std::sqrt(var), 2) << " " << units[kind] << "\n";
  }
}

nlohmann::json toJson(const sc::ScenarioResult& r) {
  nlohmann::json j;
  j["name"] = r.name;
  j["file"] = r.file.string();
  j["passed"] = r.passed;
  j["simulated_s"] = toSeconds(r.simulated);
  j["wall_s"] = r.wall_seconds;
  j["steps"] = nlohmann::json::array();
  for (const auto& s : r.steps) {
    j["steps"].push_back({{"index", s.index},
                          {"line", s.line},
                          {"step", s.description},
                          {"passed", s.passed},
                          {"message", s.message},
                          {"start_s", toSeconds(s.start)},
                          {"end_s", toSeconds(s.end)}});
  }
  j["measurements"] = nlohmann::json::object();
  for (const auto& m : r.measurements)
    j["measurements"][m.name] = {{"value", m.value}, {"unit", m.unit}};
  return j;
}

int runTestTree(const TestTreeOptions& o) {
  std::vector<sc::ScenarioResult> results;
  std::vector<sc::ScenarioSetupError> invalid;
  for (const auto& file : o.files) {
    std::cout << "scenario " << file << "\n" << std::flush;
    sc::RunOptions run;
    run.seed = o.seed;
    if (o.daemon_log) run.daemon_log = &std::cerr;
    if (!o.run_log.empty()) {
      run.run_log = o.files.size() == 1
                        ? std::filesystem::path(o.run_log)
                        : std::filesystem::path(o.run_log + "." +
                                                std::to_string(results.size() + invalid.size()));
    }
    run.callbacks.step_finished = [](const sc::StepOutcome& s) {
      std::cout << sc::formatStep(s) << "\n" << std::flush;
    };
    try {
      sc::ScenarioResult r = sc::runScenarioFile(file, run);
      std::cout << (r.passed ? "PASS " : "FAIL ") << r.name << ": " << r.steps.size() << " steps, "
                << fixed(toSeconds(r.simulated), 1) << " s simulated in "
                << fixed(r.wall_seconds, 2) << " s\n";
      printMeasurements(r, std::cout);
      results.push_back(std::move(r));
    } catch (const std::exception& e) {
      // Invalid scenario, or a tree / world / layout that does not load: not run.
      std::cerr << e.what() << "\n";
      std::cout << "INVALID " << file << "\n";
      invalid.push_back({file, e.what()});
    }
  }
  std::size_t passed = 0;
  for (const auto& r : results) passed += r.passed ? 1 : 0;
  std::cout << passed << " of " << o.files.size() << " scenarios passed";
  if (!invalid.empty()) std::cout << ", " << invalid.size() << " invalid";
  std::cout << "\n";
  int code = !invalid.empty() ? 2 : (passed == results.size() ? 0 : 1);
  if (!o.junit.empty()) {
    try {
      sc::writeJUnitXml(o.junit, results, invalid);
    } catch (const std::exception& e) {
      std::cerr << "laserbt test-tree: " << e.what() << "\n";
      code = 2;
    }
  }
  if (o.json) {
    nlohmann::json j;
    j["passed"] = code == 0;
    j["scenarios"] = nlohmann::json::array();
    for (const auto& r : results) j["scenarios"].push_back(toJson(r));
    j["invalid"] = nlohmann::json::array();
    for (const auto& e : invalid)
      j["invalid"].push_back({{"file", e.file.string()}, {"error", e.message}});
    std::cout << j.dump() << "\n";
  }
  return code;
}

}  // namespace

void addTestTreeCommand(CLI::App& app, CommandResult& result) {
  auto* cmd = app.add_subcommand("test-tree", "Run tree-level scenario tests in simulation");
  auto o = std::make_shared<TestTreeOptions>();
  cmd->add_option("SCENARIO", o->files, "Scenario files (trees/scenarios/README.md)")->required();
  cmd->add_option("--junit", o->junit, "Write the results as JUnit XML to this file");
  cmd->add_option("--seed", o->seed, "Override every scenario's seed");
  cmd->add_option("--run-log", o->run_log,
                  "Daemon run log (JSON lines); with several scenarios, FILE.0, FILE.1, ...");
  cmd->add_flag("--json", o->json, "Last line: the results as one JSON object");
  cmd->add_flag("--daemon-log", o->daemon_log, "Print the daemon's log lines on stderr");
  cmd->callback([o, &result] { result.exit_code = runTestTree(*o); });
}

}  // namespace laserbt::apps
