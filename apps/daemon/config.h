#pragma once
// The daemon's configuration file (schema in apps/daemon/README.md). Loaded once at start-up:
// every mistake is a setup mistake and throws ConfigError naming the file and line.

#include <chrono>
#include <filesystem>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>

#include "core/clock.h"
#include "perception/spot_pipeline.h"  // SpotPipelineParams, SteadyLightParams, TemporalGateParams

namespace laserbt::daemon {

/// Where one device comes from. `source` is "plugin" (a driver plugin library, see
/// drivers/plugin_abi.h) or any other source registered with DeviceSources ("sim" is reserved
/// for the simulated world).
struct DeviceConfig {
  std::string source = "plugin";
  std::filesystem::path library;                  ///< plugin library (absolute after loading)
  std::map<std::string, std::string> parameters;  ///< key=value strings for the factory
  int line = 0;                                   ///< where it was declared, for messages
};

/// Timing of the daemon's loops. All durations are measured on the daemon's Clock.
struct RateConfig {
  double tree_hz = 50.0;      ///< tree tick rate [Hz], > 0
  double control_hz = 250.0;  ///< motion/control loop rate [Hz], > 0
  /// No new camera frame for longer than this is a fault (arm stopped, tree halted) [ns].
  Duration camera_timeout = std::chrono::milliseconds(500);
  /// A velocity command not refreshed for this long is dropped and the arm stopped [ns]. The
  /// paper's Cartesian layer uses 0.1 s.
  Duration command_timeout = std::chrono::milliseconds(100);
  Duration reload_poll = std::chrono::milliseconds(500);     ///< tree/layout mtime poll period [ns]
  Duration run_log_period = std::chrono::milliseconds(100);  ///< run-log line period [ns]
};

/// The control API's address. A non-loopback host requires a token.
struct ApiConfig {
  std::string host = "127.0.0.1";
  int port = 7411;    ///< 0 = any free port (tests)
  std::string token;  ///< empty = no authentication (loopback only)
  bool enabled = true;
};

/// `<record dir="..." png_compression="1"/>`: the camera frames the daemon uses are written to
/// a recording (apps/daemon/frame_recorder.h, drivers/recording.h).
struct RecordConfig {
  std::filesystem::path dir;  ///< must not hold a recording yet
  int png_compression = 1;    ///< zlib level 0..9 (drivers::RecorderParams)
  /// At most this many frames (0: no limit); 18 000 is 10 minutes of a 30 Hz camera.
  long max_frames = 18000;
  int line = 0;               ///< where it was declared, for messages
};

struct DaemonConfig {
  std::filesystem::path file;  ///< the config file itself (empty when built in code)
  std::optional<DeviceConfig> camera;
  std::optional<DeviceConfig> arm;
  std::optional<DeviceConfig> gripper;    ///< optional device
  std::optional<DeviceConfig> feedback;   ///< optional device
  std::filesystem::path tree_file;        ///< the tree to run
  std::string main_tree;                  ///< overrides the file's main_tree_to_execute
  bool autostart = false;                 ///< start ticking as soon as the daemon is up
  std::filesystem::path keyboard_layout;  ///< watched like the tree (empty = none)
  /// Camera-to-robot calibration (`laserbt calibrate`); without it the spot is not detected.
  std::filesystem::path calibration;
  std::filesystem::path robot_model;  ///< URDF (an SRDF of the same stem beside it is read too)
  std::string detector = "combined";  ///< spot detector name (perception::makeSpotDetector)
  /// The temporal gate's minimum detector confidence (perception::TemporalGateParams::
  /// min_confidence), 0 < gate <= 1. Higher: fewer false spots, more dropouts (see the
  /// operating points in perception/models/README.md).
  double spot_gate = perception::TemporalGateParams{}.min_confidence;
  /// A light too steady to be a pointer is ignored: `<perception steady_s steady_px>` set
  /// steady_for_s and steady_px; steady_s = 0 turns that off.
  perception::SteadyLightParams steady;
  /// Of two spots at once (a beam split by an outline), the one this much higher is followed
  /// [m] (`<perception split_rise_m>`, perception::SpotPipelineParams::split_rise_m); 0 turns
  /// that off.
  double split_rise_m = perception::SpotPipelineParams{}.split_rise_m;
  /// Which way is up in base_link, for split_rise_m (`<perception up="x y z">`,
  /// perception::SpotPipelineParams::up): +z unless the arm hangs on a wall or from above.
  Eigen::Vector3d up = perception::SpotPipelineParams{}.up;
  int perception_line = 0;        ///< where `<perception>` was declared (0: not given)
  std::filesystem::path run_log;  ///< JSON-lines run log (empty = none)
  std::optional<RecordConfig> record;  ///< recording of the camera frames (none: not recorded)
  RateConfig rates;
  ApiConfig api;
};

/// The config file's name for messages: "<config>" for a config built in code.
inline std::string configName(const DaemonConfig& config) {
  return config.file.empty() ? "<config>" : config.file.string();
}

/// A config mistake. what() is "FILE:LINE: error: message".
class ConfigError : public std::runtime_error {
 public:
  ConfigError(const std::string& file, int line, const std::string& message);
  const std::string& file() const { return file_; }
  int line() const { return line_; }

 private:
  std::string file_;
  int line_;
};

/// Reads a config file. Relative paths inside it are resolved against its folder. Throws
/// ConfigError on a missing file, malformed XML, unknown elements or attributes, bad values,
/// a missing camera, arm or tree, or a non-loopback API address without a token.
DaemonConfig loadDaemonConfig(const std::filesystem::path& file);
/// The same for XML in memory; relative paths resolve against `base_dir`.
DaemonConfig parseDaemonConfig(const std::string& xml, const std::string& file_name,
                               const std::filesystem::path& base_dir);

/// Parses "HOST:PORT" (port 0..65535). Throws std::invalid_argument naming the text.
ApiConfig parseListenAddress(const std::string& text, ApiConfig base = {});
/// True for "127.0.0.1" (any 127.x.y.z), "localhost" and "::1".
bool isLoopback(const std::string& host);
/// Throws std::invalid_argument when the API would listen on a non-loopback host without a token.
void checkApiSecurity(const ApiConfig& api);

}  // namespace laserbt::daemon
