// `laserbt run [--config FILE] [--listen HOST:PORT]`: the runtime daemon (apps/daemon/).
// Runs until SIGINT or SIGTERM, then stops the arm and exits 0.

#include <CLI/CLI.hpp>

#include <pthread.h>
#include <signal.h>

#include <iostream>
#include <optional>
#include <string>

#include "apps/commands.h"
#include "apps/daemon/config.h"
#include "apps/daemon/control_server.h"
#include "apps/daemon/daemon.h"
#include "apps/daemon/devices.h"
#include "apps/registry.h"
#include "core/clock.h"
#include "perception/keyboard_layout.h"

namespace laserbt::apps {

namespace {

struct RunOptions {
  std::string config;
  std::string listen;
};

int runDaemon(const RunOptions& opts) {
  if (opts.config.empty()) {
    std::cerr << "laserbt run: error: the built-in simulated world is not available yet; pass "
                 "--config FILE (see apps/daemon/README.md)\n";
    return 2;
  }
  daemon::DaemonConfig config;
  try {
    config = daemon::loadDaemonConfig(opts.config);
    if (!opts.listen.empty()) {
      config.api = daemon::parseListenAddress(opts.listen, config.api);
      daemon::checkApiSecurity(config.api);
    }
  } catch (const std::exception& e) {
    std::cerr << "laserbt run: " << e.what() << "\n";
    return 2;
  }

  // Block the stop signals in every thread (threads inherit the mask) and wait for them below:
  // the shutdown then runs as ordinary code, not in a signal handler.
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGINT);
  sigaddset(&stop_signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);

  SteadyClock clock;
  try {
    daemon::DeviceSet devices = daemon::DeviceSources().create(config, clock);
    daemon::DaemonOptions options;
    options.log_stream = &std::cerr;
    options.layout_validator = [](const std::filesystem::path& file) -> std::vector<std::string> {
      try {
        perception::loadKeyboardLayout(file.string());
      } catch (const std::exception& e) {
        return {e.what()};
      }
      return {};
    };
    daemon::Daemon d(
        config, std::move(devices), clock, [](daemon::RobotContext&) { return makeRegistry(); },
        std::move(options));
    d.startThreads();
    std::optional<daemon::ControlServer> server;
    if (config.api.enabled) server.emplace(d, config.api);
    int signal_number = 0;
    sigwait(&stop_signals, &signal_number);
    d.logger().info(std::string("received ") + (signal_number == SIGINT ? "SIGINT" : "SIGTERM") +
                    "; shutting down");
    server.reset();
    d.shutdown();
  } catch (const std::exception& e) {
    std::cerr << "laserbt run: error: " << e.what() << "\n";
    return 2;
  }
  return 0;
}

}  // namespace

void addRunCommand(CLI::App& app, CommandResult& result) {
  auto opts = std::make_shared<RunOptions>();
  CLI::App* cmd = app.add_subcommand("run", "the runtime daemon with its HTTP/JSON control API");
  cmd->add_option("--config", opts->config, "daemon config file (apps/daemon/README.md)");
  cmd->add_option("--listen", opts->listen,
                  "control API address HOST:PORT (default 127.0.0.1:7411; port 0 = any free)");
  cmd->callback([opts, &result] { result.exit_code = runDaemon(*opts); });
}

}  // namespace laserbt::apps
