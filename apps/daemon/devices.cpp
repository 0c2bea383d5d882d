#include "apps/daemon/devices.h"

#include <stdexcept>

#include "drivers/plugin_loader.h"

namespace laserbt::daemon {

namespace {

DeviceSource pluginSource() {
  DeviceSource s;
  s.camera = [](const DeviceConfig& d, const Clock& c) {
    return drivers::PluginLibrary::load(d.library).createCamera(d.parameters, c);
  };
  s.arm = [](const DeviceConfig& d, const Clock& c) {
    return drivers::PluginLibrary::load(d.library).createArm(d.parameters, c);
  };
  s.gripper = [](const DeviceConfig& d, const Clock& c) {
    return drivers::PluginLibrary::load(d.library).createGripper(d.parameters, c);
  };
  s.feedback = [](const DeviceConfig& d, const Clock& c) {
    return drivers::PluginLibrary::load(d.library).createFeedback(d.parameters, c);
  };
  return s;
}

}  // namespace

DeviceSources::DeviceSources() { sources_.emplace("plugin", pluginSource()); }

void DeviceSources::add(const std::string& name, DeviceSource source) {
  sources_[name] = std::move(source);
}

DeviceSet DeviceSources::create(const DaemonConfig& config, const Clock& clock) const {
  const std::string file = configName(config);
  auto make = [&](const std::optional<DeviceConfig>& device, const char* kind, auto member)
      -> decltype((std::declval<DeviceSource>().*member)(std::declval<DeviceConfig>(), clock)) {
    if (!device) return nullptr;
    const auto it = sources_.find(device->source);
    if (it == sources_.end() || !(it->second.*member)) {
      std::string known;
      for (const auto& [name, source] : sources_) {
        if (source.*member) known += (known.empty() ? "" : ", ") + name;
      }
      throw std::runtime_error(file + ":" + std::to_string(device->line) + ": error: no " + kind +
                               " source '" + device->source + "' (known: " + known + ")");
    }
    try {
      auto made = (it->second.*member)(*device, clock);
      if (!made) throw std::runtime_error("the source returned no device");
      return made;
    } catch (const std::exception& e) {
      throw std::runtime_error(file + ":" + std::to_string(device->line) +
                               ": error: cannot create the " + kind + ": " + e.what());
    }
  };
  DeviceSet set;
  set.camera = make(config.camera, "camera", &DeviceSource::camera);
  set.arm = make(config.arm, "arm", &DeviceSource::arm);
  set.gripper = make(config.gripper, "gripper", &DeviceSource::gripper);
  set.feedback = make(config.feedback, "feedback", &DeviceSource::feedback);
  if (!set.camera) throw std::runtime_error(file + ": error: no camera configured");
  if (!set.arm) throw std::runtime_error(file + ": error: no arm configured");
  return set;
}

}  // namespace laserbt::daemon
