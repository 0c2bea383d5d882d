#pragma once
// `laserbt demo`: the daemon on the default simulated world with a scripted user doing the
// paper's bread and bottle tasks end to end (each one a scenario of trees/scenarios/, run by
// the scenario runner), and what it leaves behind in the output folder:
//   <task>_run.jsonl     the daemon's run log (JSON lines, every 0.1 s of daemon time)
//   <task>_plot.png/svg  the run log as the paper's figures (tools/plot_run.py)
//   camera_strip.png     camera frames at the moments the user rests the laser, with the
//                        detection of the daemon's default detector ("combined") drawn
//   summary.json         every step's outcome, the measurements, the reaching comparison
// and, when a reaching scenario is given, the paper's comparison figures (time to complete,
// final error per target) for our interface next to the paper's laser figures.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

namespace laserbt::apps::demo {

/// One task of the demo.
struct DemoTask {
  std::string name;                ///< short name, used in file names ("bread")
  std::filesystem::path scenario;  ///< its scenario file
};

/// Options of a demo run. Defaults: the shipped bread, bottle and reaching scenarios,
/// /usr/bin/python3 and the source tree's tools/plot_run.py.
struct DemoOptions {
  std::filesystem::path out_dir = "demo-out";  ///< created when missing
  std::vector<DemoTask> tasks = defaultTasks();
  /// The reaching task of the paper's comparison; empty: not run.
  std::filesystem::path reaching_scenario = defaultReachingScenario();
  std::filesystem::path python = "/usr/bin/python3";
  std::filesystem::path plot_tool = defaultPlotTool();  ///< empty: no plots (a failure)
  bool svg = true;                                      ///< also write SVG plots
  int strip_frames_per_task = 4;     ///< camera frames of each task in the strip, > 0
  std::uint64_t camera_seed = 7;     ///< camera noise of the strip's frames (task i: seed + i)
  std::ostream* progress = nullptr;  ///< progress lines as the demo goes (null: quiet)

  /// bread: trees/scenarios/cut_bread.xml, bottle: trees/scenarios/bottle.xml (the first
  /// cut_bread*.xml / bottle*.xml when those exact names are missing).
  static std::vector<DemoTask> defaultTasks();
  /// trees/scenarios/reaching.xml (or the first reaching*.xml); empty when there is none.
  static std::filesystem::path defaultReachingScenario();
  /// tools/plot_run.py of the source tree (set at build time).
  static std::filesystem::path defaultPlotTool();
};

/// The outcome of one task.
struct TaskOutcome {
  std::string name;
  std::filesystem::path scenario;
  bool passed = false;
  std::string error;  ///< set when the scenario could not be run at all (invalid, unloadable)
  std::vector<std::string> failed_steps;  ///< formatted failed steps
  std::filesystem::path run_log;
  std::filesystem::path plot;  ///< empty when no plot was written
  double simulated_s = 0.0;    ///< simulated time the task took [s]
};

/// One target of the reaching task, as measured in simulation.
struct ReachingTarget {
  std::string name;
  std::optional<double> time_s;   ///< time to reach it [s]
  std::optional<double> error_m;  ///< final tool-to-target distance [m]
};

/// The reaching comparison.
struct ReachingFigures {
  bool passed = false;
  std::string error;  ///< set when the scenario could not be run
  std::vector<ReachingTarget> targets;
  std::optional<double> total_time_s;  ///< time to complete all targets [s]
};

struct DemoResult {
  std::vector<TaskOutcome> tasks;
  bool plots_ok = false;    ///< every task's plot was written
  std::string plot_error;   ///< why not (python or matplotlib missing, tool failed)
  bool strip_ok = false;    ///< the camera strip was written
  std::string strip_error;  ///< why not
  std::filesystem::path strip;
  std::optional<ReachingFigures> reaching;
  std::filesystem::path summary;  ///< summary.json
  /// Every task passed and every file was written (the reaching task only informs).
  bool ok() const;
};

/// Runs the demo. Throws std::invalid_argument for bad options (no tasks, a task without a
/// name or without a scenario file, strip_frames_per_task <= 0) and std::runtime_error when the
/// output folder cannot be created; everything that goes wrong later (an invalid scenario, a
/// failed step, no python) is reported in the result and on `progress`.
DemoResult runDemo(const DemoOptions& options);

/// The reaching comparison as printed by the demo: our figures per target and in total, next
/// to the paper's laser interface (26.9 +- 7.1 s, 30 +- 5 mm).
std::string formatReaching(const ReachingFigures& figures);

}  // namespace laserbt::apps::demo
