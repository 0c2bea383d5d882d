#pragma once
// Each `laserbt` sub-command lives in its own apps/cmd_<name>.cpp and registers itself here.
// A command's callback returns the process exit code through CommandResult.

#include <functional>

namespace CLI {
class App;
}

namespace laserbt::apps {

/// Set by a command's callback; main() returns it.
struct CommandResult {
  int exit_code = 0;
};

void addValidateCommand(CLI::App& app, CommandResult& result);
void addNodesCommand(CLI::App& app, CommandResult& result);
void addExecCommand(CLI::App& app, CommandResult& result);
void addBenchCommand(CLI::App& app, CommandResult& result);
void addRenderCommand(CLI::App& app, CommandResult& result);
void addEvalDetectorCommand(CLI::App& app, CommandResult& result);
void addCalibrateCommand(CLI::App& app, CommandResult& result);
void addRunCommand(CLI::App& app, CommandResult& result);
void addDemoCommand(CLI::App& app, CommandResult& result);
void addTestTreeCommand(CLI::App& app, CommandResult& result);

}  // namespace laserbt::apps
