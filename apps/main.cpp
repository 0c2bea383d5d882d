// laserbt: the one command-line program (see DESIGN.md, "The command line").

#include <CLI/CLI.hpp>

#include <exception>
#include <iostream>

#include "apps/commands.h"

int main(int argc, char** argv) {
  CLI::App app{"laserbt: laser-pointer driven assistive robot arm, as behaviour trees"};
  app.require_subcommand(1);
  laserbt::apps::CommandResult result;
  laserbt::apps::addValidateCommand(app, result);
  laserbt::apps::addNodesCommand(app, result);
  laserbt::apps::addExecCommand(app, result);
  laserbt::apps::addBenchCommand(app, result);
  laserbt::apps::addRenderCommand(app, result);
  laserbt::apps::addEvalDetectorCommand(app, result);
  laserbt::apps::addCalibrateCommand(app, result);
  laserbt::apps::addRunCommand(app, result);
  laserbt::apps::addDemoCommand(app, result);
  laserbt::apps::addTestTreeCommand(app, result);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  } catch (const std::exception& e) {
    std::cerr << "laserbt: error: " << e.what() << "\n";
    return 2;
  }
  return result.exit_code;
}
