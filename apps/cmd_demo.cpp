// `laserbt demo [--out DIR] [--no-reaching] [--task NAME=SCENARIO]...`: the bread and bottle
// tasks end to end on the default simulated world with a scripted user
// (apps/demo/demo_runner.h); writes the run logs, the plots, the camera strip and a summary to
// DIR, and prints the reaching comparison with the paper's.
// Exit 0 only when every task succeeded and every file was written; 1 otherwise.

#include <CLI/CLI.hpp>

#include <iostream>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "apps/commands.h"
#include "apps/demo/demo_runner.h"

namespace laserbt::apps {

void addDemoCommand(CLI::App& app, CommandResult& result) {
  auto* cmd = app.add_subcommand(
      "demo",
      "the bread and bottle tasks on the simulated world with a scripted user; writes run "
      "logs, plots and a camera strip");
  auto out = std::make_shared<std::string>("demo-out");
  auto no_reaching = std::make_shared<bool>(false);
  auto tasks = std::make_shared<std::vector<std::string>>();
  cmd->add_option("--out", *out, "output folder (created when missing)")->capture_default_str();
  cmd->add_flag("--no-reaching", *no_reaching, "skip the reaching task of the paper's comparison");
  cmd->add_option("--task", *tasks,
                  "NAME=SCENARIO: run this scenario file as a task instead of the bread and "
                  "bottle tasks (repeatable)")
      ->allow_extra_args(false);
  cmd->callback([out, no_reaching, tasks, &result] {
    demo::DemoOptions options;
    options.out_dir = *out;
    options.progress = &std::cout;
    if (*no_reaching) options.reaching_scenario.clear();
    if (!tasks->empty()) options.tasks.clear();
    for (const std::string& spec : *tasks) {
      const auto eq = spec.find('=');
      if (eq == std::string::npos || eq == 0 || eq + 1 == spec.size()) {
        throw std::invalid_argument("demo: --task takes NAME=SCENARIO, got '" + spec + "'");
      }
      options.tasks.push_back({spec.substr(0, eq), spec.substr(eq + 1)});
    }
    const demo::DemoResult r = demo::runDemo(options);
    result.exit_code = r.ok() ? 0 : 1;
  });
}

}  // namespace laserbt::apps
