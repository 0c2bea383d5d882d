// `laserbt bench NAME [--json]` and the options of single benchmarks.

#include <CLI/CLI.hpp>

#include <functional>
#include <iostream>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "apps/benches.h"
#include "apps/commands.h"

namespace laserbt::apps {

void addBenchCommand(CLI::App& app, CommandResult& result) {
  auto* cmd = app.add_subcommand(
      "bench",
      "Print benchmark figures (tick, perception, detectors, planning, twist, latency, soak)");
  auto name = std::make_shared<std::string>();
  auto json = std::make_shared<bool>(false);
  auto tree = std::make_shared<std::string>();
  cmd->add_option("NAME", *name, "Benchmark to run")->required();
  cmd->add_flag("--json", *json, "End with one JSON object on the last line");
  cmd->add_option("--tree", *tree, "bench tick: the tree file to time; bench soak: the tree");
  auto cycles = std::make_shared<int>(0);
  auto hours = std::make_shared<double>(0.0);
  auto speed = std::make_shared<double>(50.0);
  cmd->add_option("--cycles", *cycles, "bench latency: jog cycles (default 10)");
  cmd->add_option("--sim-hours", *hours, "bench soak: simulated hours (default 1)");
  cmd->add_option("--speed", *speed, "bench soak: times real time, 0 = unpaced (default 50)");
  auto detectors = std::make_shared<std::vector<std::string>>();
  auto datasets = std::make_shared<std::vector<std::string>>();
  auto frames = std::make_shared<int>(0);
  auto rounds = std::make_shared<int>(5);
  cmd->add_option("--detector", *detectors,
                  "bench detectors: a detector name (as eval-detector); repeat it to time several "
                  "(default: classical, learned, combined)")
      ->take_all();
  cmd->add_option("--dataset", *datasets,
                  "bench detectors: folder with images and labels.csv; repeat it to pool several "
                  "(default: 120 rendered hard-set frames)")
      ->take_all();
  auto* frames_option = cmd->add_option("--frames", *frames,
                                        "bench detectors: time the first N frames (default all)");
  cmd->add_option("--rounds", *rounds, "bench detectors: timed rounds over all frames (default 5)");
  cmd->callback([name, json, tree, cycles, hours, speed, detectors, datasets, frames, frames_option,
                 rounds, &result] {
    const std::map<std::string, std::function<int(const BenchOptions&)>> benches = {
        {"tick", runTickBench},
        {"planning", runPlanningBench},
        {"twist", runTwistBench},
        {"perception", runPerceptionBench},
        {"detectors", runDetectorsBench},
        {"latency", runLatencyBench},
        {"soak", runSoakBench},
    };
    BenchOptions options;
    options.json = *json;
    options.tree_file = tree->empty() ? nullptr : tree->c_str();
    options.cycles = *cycles;
    options.sim_hours = *hours;
    options.speed = *speed;
    options.detectors = *detectors;
    options.datasets = *datasets;
    if (frames_option->count() > 0) options.frames = *frames;
    options.rounds = *rounds;
    const auto it = benches.find(*name);
    if (it == benches.end()) {
      std::cerr << "laserbt bench: unknown benchmark '" << *name << "'; known:";
      for (const auto& [known, fn] : benches) std::cerr << ' ' << known;
      std::cerr << "\n";
      result.exit_code = 2;
      return;
    }
    result.exit_code = it->second(options);
  });
}

}  // namespace laserbt::apps
