// `laserbt bench NAME [--json]`.

#include <CLI/CLI.hpp>

#include <functional>
#include <iostream>
#include <map>
#include <string>

#include "apps/benches.h"
#include "apps/commands.h"

namespace laserbt::apps {

void addBenchCommand(CLI::App& app, CommandResult& result) {
  auto* cmd =
      app.add_subcommand("bench", "Print benchmark figures (tick, perception, planning, twist, latency, soak)");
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
  cmd->callback([name, json, tree, cycles, hours, speed, &result] {
    const std::map<std::string, std::function<int(const BenchOptions&)>> benches = {
        {"tick", runTickBench},
        {"planning", runPlanningBench},
        {"twist", runTwistBench},
        {"perception", runPerceptionBench},
        {"latency", runLatencyBench},
        {"soak", runSoakBench},
    };
    BenchOptions options;
    options.json = *json;
    options.tree_file = tree->empty() ? nullptr : tree->c_str();
    options.cycles = *cycles;
    options.sim_hours = *hours;
    options.speed = *speed;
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
