#pragma once
// Loads hardware driver plugins (shared libraries, see drivers/plugin_abi.h) and creates
// devices from them. Loading happens once at start-up, so every failure is a setup mistake
// and throws std::runtime_error with the path and the reason.

#include <filesystem>
#include <map>
#include <memory>
#include <string>

#include "core/clock.h"
#include "drivers/arm.h"
#include "drivers/camera.h"
#include "drivers/feedback.h"
#include "drivers/gripper.h"

namespace laserbt::drivers {

/// Parameters for a device, as key=value strings from the daemon config.
using ParameterMap = std::map<std::string, std::string>;

namespace detail {
struct LoadedLibrary;
}

/// A loaded plugin library. Copies share the library. The library stays loaded as long as
/// this object, a copy, or any device it created is alive: devices may outlive it.
class PluginLibrary {
 public:
  /// dlopen()s `path` and checks its entry point. Throws std::runtime_error:
  /// - "cannot load driver plugin 'PATH': DLERROR" (missing file, unresolved symbols, ...)
  /// - "driver plugin 'PATH' has no entry point 'laserbt_driver_plugin': DLERROR"
  /// - "driver plugin 'PATH' returned no plugin description"
  /// - "driver plugin 'PATH' has ABI version N, this laserbt expects M"
  /// - "driver plugin 'PATH' has no name"
  static PluginLibrary load(const std::filesystem::path& path);

  const std::string& name() const;         ///< the plugin's name
  const std::string& description() const;  ///< the plugin's one-line description
  const std::filesystem::path& path() const;

  bool providesCamera() const;
  bool providesArm() const;
  bool providesGripper() const;
  bool providesFeedback() const;

  /// Create a device that stamps with `clock` (which must outlive it). Throw
  /// std::runtime_error "driver plugin 'NAME' (PATH) provides no camera" when the plugin
  /// lacks the device, and "driver plugin 'NAME' could not create a camera: MESSAGE" when the
  /// factory fails (bad parameter, hardware not found).
  std::unique_ptr<Camera> createCamera(const ParameterMap& params, const Clock& clock) const;
  std::unique_ptr<Arm> createArm(const ParameterMap& params, const Clock& clock) const;
  std::unique_ptr<Gripper> createGripper(const ParameterMap& params, const Clock& clock) const;
  std::unique_ptr<Feedback> createFeedback(const ParameterMap& params, const Clock& clock) const;

 private:
  explicit PluginLibrary(std::shared_ptr<const detail::LoadedLibrary> lib);
  std::shared_ptr<const detail::LoadedLibrary> lib_;
};

}  // namespace laserbt::drivers
