// `laserbt run [--config FILE] [--listen HOST:PORT]`: the runtime daemon (apps/daemon/).
// Runs until SIGINT or SIGTERM, then stops the arm and exits 0.

#include <CLI/CLI.hpp>

#include <pthread.h>
#include <signal.h>

#include <filesystem>
#include <iostream>
#include <optional>
#include <string>

#include "apps/commands.h"
#include "apps/daemon/config.h"
#include "apps/daemon/control_server.h"
#include "apps/daemon/daemon.h"
#include "apps/daemon/devices.h"
#include "apps/daemon/perception_processor.h"
#include "apps/registry.h"
#include "apps/sim/sim_session.h"
#include "core/clock.h"
#include "motion/reference_scene.h"
#include "motion/robot_model.h"
#include "perception/aruco_calibration.h"

namespace laserbt::apps {

namespace {

struct RunOptions {
  std::string config;
  std::string listen;
};

/// The simulated world's settings from a config whose devices come from source "sim" (the
/// camera's <param>s: world, spot_mode fast|rendered, seed).
sim::SimSessionOptions simOptions(const daemon::DaemonConfig& config) {
  sim::SimSessionOptions o;
  o.tree_file = config.tree_file;
  o.main_tree = config.main_tree;
  o.keyboard_layout = config.keyboard_layout;
  o.rates = config.rates;
  o.run_log = config.run_log;
  o.record = config.record;
  o.detector = config.detector;
  o.spot_path = daemon::spotPathParams(config);
  o.config_file = config.file;
  o.autostart = config.autostart;
  o.log_stream = &std::cerr;
  const auto& params = config.camera->parameters;
  for (const auto& [key, value] : params) {
    if (key == "world") {
      const std::filesystem::path p(value);
      o.world_file = p.is_absolute() ? p : config.file.parent_path() / p;
    } else if (key == "spot_mode") {
      if (value == "fast") {
        o.spot_mode = drivers::sim::world::SpotMode::kFast;
      } else if (value == "rendered") {
        o.spot_mode = drivers::sim::world::SpotMode::kRendered;
      } else {
        throw daemon::ConfigError(config.file.string(), config.camera->line,
                                  "spot_mode '" + value + "' is not fast or rendered");
      }
    } else if (key == "seed") {
      o.seed = std::stoull(value);
    } else {
      throw daemon::ConfigError(
          config.file.string(), config.camera->line,
          "unknown sim parameter '" + key + "' (known: world, spot_mode, seed)");
    }
  }
  // Fast mode has no detector: a <perception> given for it would be ignored without a word.
  if (o.spot_mode == drivers::sim::world::SpotMode::kFast && config.perception_line > 0) {
    std::cerr << "laserbt run: " << daemon::configName(config) << ":" << config.perception_line
              << ": warning: <perception> does not apply with spot_mode fast (the spot comes "
                 "from the laser ray with the detector's measured noise); spot_mode rendered "
                 "runs the detector and the spot path on rendered frames\n";
  }
  return o;
}

/// The configured robot model (or the reference arm) on the reference table, "home" its ready
/// pose when it can reach it.
daemon::RobotSetup robotSetup(const daemon::DaemonConfig& config) {
  if (config.robot_model.empty()) return daemon::referenceRobotSetup();
  std::filesystem::path srdf = config.robot_model;
  srdf.replace_extension(".srdf");
  std::string why_no_home;
  daemon::RobotSetup setup = daemon::robotSetupOnReferenceTable(
      motion::RobotModel::fromUrdfFile(config.robot_model.string(), std::filesystem::exists(srdf)
                                                                        ? srdf.string()
                                                                        : std::string()),
      &why_no_home);
  if (!why_no_home.empty()) {
    std::cerr << "laserbt run: warning: no 'home' pose for " << config.robot_model.string() << ": "
              << why_no_home << "\n";
  }
  return setup;
}

int waitForStopSignal(const sigset_t& stop_signals, daemon::Daemon& d) {
  int signal_number = 0;
  sigwait(&stop_signals, &signal_number);
  d.logger().info(std::string("received ") + (signal_number == SIGINT ? "SIGINT" : "SIGTERM") +
                  "; shutting down");
  return signal_number;
}

/// The daemon on the simulated world in real time (no config, or devices from source "sim").
int runSimulated(const std::optional<daemon::DaemonConfig>& config, const daemon::ApiConfig& api,
                 const sigset_t& stop_signals) {
  sim::SimSessionOptions o;
  if (config) {
    o = simOptions(*config);
  } else {
    o.log_stream = &std::cerr;
    o.autostart = true;
  }
  sim::SimSession session(o);
  session.daemon().logger().info(
      "simulated world: " + session.world().description().source + ", tree " +
      (o.tree_file.empty() ? std::string("laser_interface.xml") : o.tree_file.string()));
  session.startRealtime();
  std::optional<daemon::ControlServer> server;
  if (api.enabled) server.emplace(session.daemon(), api);
  waitForStopSignal(stop_signals, session.daemon());
  server.reset();
  session.stopRealtime();
  session.daemon().shutdown();
  return 0;
}

int runDaemon(const RunOptions& opts) {
  std::optional<daemon::DaemonConfig> config;
  daemon::ApiConfig api;
  try {
    if (!opts.config.empty()) {
      config = daemon::loadDaemonConfig(opts.config);
      api = config->api;
    }
    if (!opts.listen.empty()) {
      api = daemon::parseListenAddress(opts.listen, api);
      daemon::checkApiSecurity(api);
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

  const bool simulated = !config || (config->camera && config->camera->source == "sim");
  if (simulated) {
    try {
      return runSimulated(config, api, stop_signals);
    } catch (const std::exception& e) {
      std::cerr << "laserbt run: error: " << e.what() << "\n";
      return 2;
    }
  }
  SteadyClock clock;
  try {
    daemon::DaemonConfig& cfg = *config;
    cfg.api = api;
    daemon::DeviceSet devices = daemon::DeviceSources().create(cfg, clock);
    daemon::DaemonOptions options;
    options.log_stream = &std::cerr;
    options.robot = robotSetup(cfg);
    if (!cfg.calibration.empty()) {
      const perception::Calibration calibration =
          perception::loadCalibration(cfg.calibration.string());
      options.processor = daemon::makePerceptionProcessor(cfg.detector, calibration.X_BaseCamera,
                                                          daemon::spotPathParams(cfg));
    } else {
      std::cerr << "laserbt run: warning: " << cfg.file.string()
                << ": no <calibration file>: the spot cannot be placed, detection is off\n";
    }
    daemon::Daemon d(
        cfg, std::move(devices), clock,
        [](daemon::RobotContext& context) { return makeRegistry(&context); }, std::move(options));
    d.startThreads();
    std::optional<daemon::ControlServer> server;
    if (cfg.api.enabled) server.emplace(d, cfg.api);
    waitForStopSignal(stop_signals, d);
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
  cmd->add_option("--config", opts->config,
                  "daemon config file (apps/daemon/README.md); without it: the built-in "
                  "simulated world with trees/laser_interface.xml");
  cmd->add_option("--listen", opts->listen,
                  "control API address HOST:PORT (default 127.0.0.1:7411; port 0 = any free)");
  cmd->callback([opts, &result] { result.exit_code = runDaemon(*opts); });
}

}  // namespace laserbt::apps
