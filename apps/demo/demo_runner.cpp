#include "apps/demo/demo_runner.h"

#include <nlohmann/json.hpp>

#include <sys/wait.h>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <stdexcept>

#include "apps/daemon/config.h"
#include "apps/demo/camera_strip.h"
#include "apps/scenario/scenario_file.h"
#include "apps/scenario/scenario_runner.h"
#include "apps/sim/sim_session.h"
#include "core/clock.h"

namespace laserbt::apps::demo {
namespace fs = std::filesystem;
namespace {

// The paper's laser interface in the reaching comparison (PAPER_FACTS.md).
constexpr double kPaperTimeMean = 26.9, kPaperTimeSd = 7.1;    // [s]
constexpr double kPaperErrorMean = 30.0, kPaperErrorSd = 5.0;  // [mm]

std::string fixed(double value, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, value);
  return buf;
}

/// The shipped scenario `<stem>.xml`, else the first `<stem>*.xml` by name; empty if none.
fs::path findScenario(const std::string& stem) {
  const fs::path dir = sim::shippedTreesDirectory() / "scenarios";
  if (fs::exists(dir / (stem + ".xml"))) return dir / (stem + ".xml");
  std::vector<fs::path> found;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.starts_with(stem) && entry.path().extension() == ".xml") found.push_back(entry.path());
  }
  std::sort(found.begin(), found.end());
  return found.empty() ? fs::path{} : found.front();
}

std::string shellQuote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

/// Runs a shell command, returning its exit status and combined output.
std::pair<int, std::string> runCommand(const std::string& command) {
  std::string output;
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  if (!pipe) return {-1, "cannot start: " + command};
  std::array<char, 512> buf{};
  while (std::fgets(buf.data(), static_cast<int>(buf.size()), pipe)) output += buf.data();
  const int status = pclose(pipe);
  const int code = status == -1 ? -1 : (WIFEXITED(status) ? WEXITSTATUS(status) : 128);
  return {code, output};
}

std::string trimmed(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  return s;
}

void say(std::ostream* out, const std::string& line) {
  if (out) *out << line << '\n' << std::flush;
}

/// Up to `count` of `items`, evenly spaced, the first and last included.
std::vector<std::size_t> spread(const std::vector<std::size_t>& items, int count) {
  const int n = static_cast<int>(items.size());
  if (n <= count) return items;
  std::vector<std::size_t> out;
  for (int k = 0; k < count; ++k) {
    const int i = count == 1 ? n - 1 : static_cast<int>(std::lround(k * (n - 1.0) / (count - 1)));
    out.push_back(items[i]);
  }
  return out;
}

/// Camera frames taken while one scenario runs: at the end of every step where the user rests
/// the laser somewhere or looks away (the moments a viewer wants to see).
class StripRecorder {
 public:
  /// Frames are rendered through the camera of the task's own world, with noise from `seed`.
  StripRecorder(std::string task, const scenario::Scenario& scenario, std::uint64_t seed)
      : task_(std::move(task)), scenario_(scenario), seed_(seed) {}

  void stepFinished(const scenario::StepOutcome& step) {
    if (step.index >= scenario_.steps.size()) return;
    using Type = scenario::ScenarioStep::Type;
    const Type type = scenario_.steps[step.index].type;
    if (type == Type::kPoint || type == Type::kLookAway || type == Type::kOffTable) {
      pending_ = step.description;
    }
  }

  void controlStep(sim::SimSession& session) {
    if (!pending_) return;
    const std::string caption =
        task_ + " " + fixed(toSeconds(session.now()), 1) + " s: " + *pending_;
    pending_.reset();
    if (!camera_)
      camera_ = std::make_unique<CameraSnapshotter>(session.world().cameraParams(), seed_,
                                                    daemon::DaemonConfig{}.detector);
    tiles_.push_back(camera_->snapshot(session.world(), caption));
  }

  /// Up to `count` tiles in time order: frames with the spot in view first (spread evenly over
  /// the run, first and last included), then frames without to fill up.
  std::vector<StripTile> chosen(int count) {
    std::vector<std::size_t> with, without;
    for (std::size_t i = 0; i < tiles_.size(); ++i) (tiles_[i].truth ? with : without).push_back(i);
    std::vector<std::size_t> picked = spread(with, count);
    const std::vector<std::size_t> fill = spread(without, count - static_cast<int>(picked.size()));
    picked.insert(picked.end(), fill.begin(), fill.end());
    std::sort(picked.begin(), picked.end());
    std::vector<StripTile> out;
    for (std::size_t i : picked) out.push_back(std::move(tiles_[i]));
    return out;
  }

 private:
  std::string task_;
  const scenario::Scenario& scenario_;
  std::uint64_t seed_;
  std::unique_ptr<CameraSnapshotter> camera_;  // made at the first frame, from the world
  std::optional<std::string> pending_;
  std::vector<StripTile> tiles_;
};

ReachingFigures reachingFrom(const scenario::ScenarioResult& result) {
  ReachingFigures figures;
  figures.passed = result.passed;
  std::map<std::string, std::size_t> index;
  for (const scenario::Measurement& m : result.measurements) {
    const auto dot = m.name.rfind('.');
    const std::string target = dot == std::string::npos ? "" : m.name.substr(0, dot);
    const std::string what = dot == std::string::npos ? m.name : m.name.substr(dot + 1);
    const bool is_time = what.find("time") != std::string::npos;
    const bool is_error = what.find("error") != std::string::npos;
    if (!is_time && !is_error) continue;
    double value = m.value;
    if (m.unit == "mm") value /= 1000.0;
    if (m.unit == "ms") value /= 1000.0;
    if (target.empty() || target == "total" || target == "task") {
      if (is_time) figures.total_time_s = value;
      continue;
    }
    if (!index.contains(target)) {
      index[target] = figures.targets.size();
      figures.targets.push_back({target, {}, {}});
    }
    ReachingTarget& t = figures.targets[index[target]];
    (is_time ? t.time_s : t.error_m) = value;
  }
  // Without an explicit total: from the first step's start to the end of the step that took
  // the last measurement (however each target's own time was measured).
  if (!figures.total_time_s && !result.measurements.empty() && !result.steps.empty()) {
    const int last_line = result.measurements.back().line;
    for (const scenario::StepOutcome& step : result.steps) {
      if (step.line == last_line) {
        figures.total_time_s = toSeconds(step.end - result.steps.front().start);
      }
    }
  }
  return figures;
}

std::vector<StripTile> runTask(const DemoTask& task, std::uint64_t camera_seed,
                               const DemoOptions& options, TaskOutcome& outcome) {
  outcome.name = task.name;
  outcome.scenario = task.scenario;
  outcome.run_log = options.out_dir / (task.name + "_run.jsonl");
  std::error_code ec;
  fs::remove(outcome.run_log, ec);  // the daemon appends: start from an empty log
  say(options.progress, "== " + task.name + ": " + task.scenario.string());
  scenario::Scenario parsed;
  try {
    parsed = scenario::loadScenarioFile(task.scenario);
  } catch (const std::exception& e) {
    outcome.error = e.what();
    say(options.progress, outcome.error);
    return {};
  }
  StripRecorder recorder(task.name, parsed, camera_seed);
  scenario::RunOptions run;
  run.run_log = outcome.run_log;
  run.callbacks.step_finished = [&](const scenario::StepOutcome& step) {
    say(options.progress, "  " + scenario::formatStep(step));
    recorder.stepFinished(step);
  };
  run.callbacks.control_step = [&](sim::SimSession& session) { recorder.controlStep(session); };
  try {
    const scenario::ScenarioResult result = scenario::runScenario(parsed, run);
    outcome.passed = result.passed;
    outcome.simulated_s = toSeconds(result.simulated);
    for (const scenario::StepOutcome& step : result.steps) {
      if (!step.passed) outcome.failed_steps.push_back(scenario::formatStep(step));
    }
    say(options.progress, std::string(result.passed ? "PASS " : "FAIL ") + task.name + " (" +
                              fixed(outcome.simulated_s, 1) + " s simulated, " +
                              fixed(result.wall_seconds, 2) + " s wall)");
  } catch (const std::exception& e) {
    outcome.error = e.what();
    say(options.progress, "FAIL " + task.name + ": " + outcome.error);
  }
  return recorder.chosen(options.strip_frames_per_task);
}

/// Plots every task's run log with one call of the plot tool (matplotlib starts once).
void plotAll(const DemoOptions& options, DemoResult& result) {
  if (options.plot_tool.empty()) {
    result.plot_error = "no plot tool configured";
    return;
  }
  if (!fs::exists(options.python)) {
    result.plot_error = "python not found at " + options.python.string() +
                        ": plots not written (Debian: apt-get install python3 python3-matplotlib)";
    return;
  }
  if (!fs::exists(options.plot_tool)) {
    result.plot_error = "plot tool not found at " + options.plot_tool.string();
    return;
  }
  std::string command = shellQuote(options.python.string()) + " " +
                        shellQuote(options.plot_tool.string()) + (options.svg ? " --svg" : "");
  std::vector<TaskOutcome*> plotted;
  for (TaskOutcome& task : result.tasks) {
    if (!fs::exists(task.run_log)) continue;
    command += " " + shellQuote(task.run_log.string() + "=" +
                                (options.out_dir / (task.name + "_plot.png")).string());
    plotted.push_back(&task);
  }
  if (plotted.empty()) {
    result.plot_error = "no run log to plot";
    return;
  }
  const auto [code, output] = runCommand(command);
  if (!output.empty()) say(options.progress, trimmed(output));
  if (code != 0) {
    result.plot_error =
        code == 3 ? "matplotlib is missing for " + options.python.string() +
                        ": plots not written (Debian: apt-get install "
                        "python3-matplotlib)"
                  : "the plot tool failed (exit " + std::to_string(code) + "): " + trimmed(output);
    return;
  }
  for (TaskOutcome* task : plotted) task->plot = options.out_dir / (task->name + "_plot.png");
  result.plots_ok = plotted.size() == result.tasks.size();
  if (!result.plots_ok) result.plot_error = "a task left no run log to plot";
}

void writeSummary(const DemoResult& result, const fs::path& file) {
  nlohmann::json j;
  j["ok"] = result.ok();
  for (const TaskOutcome& t : result.tasks) {
    j["tasks"].push_back({{"name", t.name},
                          {"scenario", t.scenario.string()},
                          {"passed", t.passed},
                          {"error", t.error},
                          {"failed_steps", t.failed_steps},
                          {"run_log", t.run_log.filename().string()},
                          {"plot", t.plot.empty() ? "" : t.plot.filename().string()},
                          {"simulated_s", t.simulated_s}});
  }
  j["plots_ok"] = result.plots_ok;
  j["plot_error"] = result.plot_error;
  j["strip"] = result.strip_ok ? result.strip.filename().string() : "";
  j["strip_error"] = result.strip_error;
  if (result.reaching) {
    nlohmann::json r{{"passed", result.reaching->passed}, {"error", result.reaching->error}};
    r["targets"] = nlohmann::json::array();
    for (const ReachingTarget& t : result.reaching->targets) {
      r["targets"].push_back({{"name", t.name},
                              {"time_s", t.time_s ? nlohmann::json(*t.time_s) : nullptr},
                              {"error_m", t.error_m ? nlohmann::json(*t.error_m) : nullptr}});
    }
    r["total_time_s"] =
        result.reaching->total_time_s ? nlohmann::json(*result.reaching->total_time_s) : nullptr;
    r["paper_laser"] = {{"time_s", kPaperTimeMean},
                        {"time_sd_s", kPaperTimeSd},
                        {"error_mm", kPaperErrorMean},
                        {"error_sd_mm", kPaperErrorSd}};
    j["reaching"] = r;
  }
  std::ofstream out(file);
  out << j.dump(2) << '\n';
}

}  // namespace

std::vector<DemoTask> DemoOptions::defaultTasks() {
  return {{"bread", findScenario("cut_bread")}, {"bottle", findScenario("bottle")}};
}

fs::path DemoOptions::defaultReachingScenario() { return findScenario("reaching"); }

fs::path DemoOptions::defaultPlotTool() { return LASERBT_PLOT_TOOL; }

bool DemoResult::ok() const {
  if (tasks.empty() || !plots_ok || !strip_ok) return false;
  return std::all_of(tasks.begin(), tasks.end(), [](const TaskOutcome& t) { return t.passed; });
}

std::string formatReaching(const ReachingFigures& figures) {
  std::ostringstream out;
  out << "reaching task (simulated user, laser interface) vs the paper's laser interface\n";
  if (!figures.error.empty()) {
    out << "  not run: " << figures.error << "\n";
    return out.str();
  }
  out << "  target        time [s]   final error [mm]\n";
  for (const ReachingTarget& t : figures.targets) {
    std::string name = t.name;
    name.resize(std::max<std::size_t>(name.size(), 12), ' ');
    out << "  " << name << "  " << (t.time_s ? fixed(*t.time_s, 1) : std::string("-")) << "       "
        << (t.error_m ? fixed(*t.error_m * 1000.0, 1) : std::string("-")) << "\n";
  }
  double worst = -1.0, sum = 0.0;
  int errors = 0;
  for (const ReachingTarget& t : figures.targets) {
    if (!t.error_m) continue;
    worst = std::max(worst, *t.error_m * 1000.0);
    sum += *t.error_m * 1000.0;
    ++errors;
  }
  out << "  ours:  time to complete "
      << (figures.total_time_s ? fixed(*figures.total_time_s, 1) + " s" : std::string("-"))
      << ", final error mean " << (errors ? fixed(sum / errors, 1) + " mm" : std::string("-"))
      << " (worst " << (errors ? fixed(worst, 1) + " mm" : std::string("-")) << ")"
      << (figures.passed ? "" : "  [scenario FAILED]") << "\n";
  out << "  paper: time to complete " << fixed(kPaperTimeMean, 1) << " +- "
      << fixed(kPaperTimeSd, 1) << " s, final error " << fixed(kPaperErrorMean, 0) << " +- "
      << fixed(kPaperErrorSd, 0) << " mm (4 users x 3 trials, real robot)\n";
  return out.str();
}

DemoResult runDemo(const DemoOptions& options) {
  if (options.tasks.empty()) throw std::invalid_argument("demo: no tasks to run");
  if (options.strip_frames_per_task <= 0) {
    throw std::invalid_argument("demo: strip_frames_per_task must be > 0, got " +
                                std::to_string(options.strip_frames_per_task));
  }
  std::error_code ec;
  fs::create_directories(options.out_dir, ec);
  if (ec || !fs::is_directory(options.out_dir)) {
    throw std::runtime_error("demo: cannot create the output folder '" + options.out_dir.string() +
                             "'" + (ec ? ": " + ec.message() : ""));
  }

  for (const DemoTask& t : options.tasks) {
    if (t.name.empty()) throw std::invalid_argument("demo: a task has no name");
    if (t.scenario.empty()) {
      throw std::invalid_argument("demo: no scenario file for task '" + t.name + "' (looked in " +
                                  (sim::shippedTreesDirectory() / "scenarios").string() + ")");
    }
  }

  DemoResult result;
  std::vector<StripTile> tiles;
  for (std::size_t i = 0; i < options.tasks.size(); ++i) {
    TaskOutcome outcome;
    std::vector<StripTile> task_tiles =
        runTask(options.tasks[i], options.camera_seed + i, options, outcome);
    for (StripTile& tile : task_tiles) tiles.push_back(std::move(tile));
    result.tasks.push_back(std::move(outcome));
  }

  say(options.progress, "== plots");
  plotAll(options, result);
  if (!result.plots_ok) say(options.progress, "plots: " + result.plot_error);

  result.strip = options.out_dir / "camera_strip.png";
  try {
    if (tiles.empty()) throw std::runtime_error("no camera frames were taken");
    writeCameraStrip(tiles, result.strip);
    result.strip_ok = true;
    int found = 0, visible = 0;
    for (const StripTile& t : tiles) {
      if (!t.truth) continue;
      ++visible;
      if (t.detected && (*t.detected - *t.truth).norm() <= StripParams{}.match_radius) ++found;
    }
    say(options.progress, "camera strip: " + std::to_string(tiles.size()) +
                              " frames, spot found in " + std::to_string(found) + " of " +
                              std::to_string(visible) + " with a spot in view -> " +
                              result.strip.string());
  } catch (const std::exception& e) {
    result.strip_error = e.what();
    say(options.progress, "camera strip: " + result.strip_error);
  }

  if (!options.reaching_scenario.empty()) {
    say(options.progress, "== reaching: " + options.reaching_scenario.string());
    ReachingFigures figures;
    try {
      scenario::RunOptions run;
      run.callbacks.step_finished = [&](const scenario::StepOutcome& step) {
        say(options.progress, "  " + scenario::formatStep(step));
      };
      const scenario::ScenarioResult r = scenario::runScenarioFile(options.reaching_scenario, run);
      figures = reachingFrom(r);
    } catch (const std::exception& e) {
      figures.error = e.what();
    }
    say(options.progress, trimmed(formatReaching(figures)));
    result.reaching = figures;
  }

  result.summary = options.out_dir / "summary.json";
  writeSummary(result, result.summary);
  say(options.progress, std::string(result.ok() ? "demo: OK" : "demo: FAILED") + ", outputs in " +
                            options.out_dir.string());
  return result;
}

}  // namespace laserbt::apps::demo
