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
      app.add_subcommand("bench", "Print benchmark figures (tick, perception, planning, twist)");
  auto name = std::make_shared<std::string>();
  auto json = std::make_shared<bool>(false);
  auto tree = std::make_shared<std::string>();
  cmd->add_option("NAME", *name, "Benchmark to run")->required();
  cmd->add_flag("--json", *json, "End with one JSON object on the last line");
  cmd->add_option("--tree", *tree, "bench tick: the tree file to time");
  cmd->callback([name, json, tree, &result] {
    const std::map<std::string, std::function<int(const BenchOptions&)>> benches = {
        {"tick", runTickBench},
        {"planning", runPlanningBench},
        {"twist", runTwistBench},
        {"perception", runPerceptionBench},
    };
    BenchOptions options;
    options.json = *json;
    options.tree_file = tree->empty() ? nullptr : tree->c_str();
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
