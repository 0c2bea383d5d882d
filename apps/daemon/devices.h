#pragma once
// The devices the daemon drives, and where they come from. A device source is a named factory:
// "plugin" (driver plugin libraries, drivers/plugin_loader.h) is built in; others may be added.
// Devices of source "sim" are not made here: they share one simulated world, which
// apps/sim/sim_session.h builds whole and hands to the daemon as a DeviceSet (`laserbt run`
// takes that path for a config whose camera is "sim"). The daemon never knows which it runs on.

#include <functional>
#include <map>
#include <memory>
#include <string>

#include "apps/daemon/config.h"
#include "core/clock.h"
#include "drivers/arm.h"
#include "drivers/camera.h"
#include "drivers/feedback.h"
#include "drivers/gripper.h"

namespace laserbt::daemon {

/// The daemon's devices. Camera and arm are required, gripper and feedback optional (null).
struct DeviceSet {
  std::unique_ptr<drivers::Camera> camera;
  std::unique_ptr<drivers::Arm> arm;
  std::unique_ptr<drivers::Gripper> gripper;
  std::unique_ptr<drivers::Feedback> feedback;
};

/// Creates one kind of device from its config entry. Throws std::runtime_error on failure.
struct DeviceSource {
  std::function<std::unique_ptr<drivers::Camera>(const DeviceConfig&, const Clock&)> camera;
  std::function<std::unique_ptr<drivers::Arm>(const DeviceConfig&, const Clock&)> arm;
  std::function<std::unique_ptr<drivers::Gripper>(const DeviceConfig&, const Clock&)> gripper;
  std::function<std::unique_ptr<drivers::Feedback>(const DeviceConfig&, const Clock&)> feedback;
};

/// Device sources by name. Starts with "plugin".
class DeviceSources {
 public:
  DeviceSources();
  /// Adds or replaces a source (e.g. "sim").
  void add(const std::string& name, DeviceSource source);
  /// Builds every configured device on `clock` (which must outlive them). Throws
  /// std::runtime_error "FILE:LINE: error: cannot create the arm: REASON", naming an unknown
  /// source together with the known ones.
  DeviceSet create(const DaemonConfig& config, const Clock& clock) const;

 private:
  std::map<std::string, DeviceSource> sources_;
};

}  // namespace laserbt::daemon
