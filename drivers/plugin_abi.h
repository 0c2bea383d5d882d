#pragma once
// The entry point of a hardware driver plugin: a shared library that exports
//
//   extern "C" const laserbt_driver_plugin_v1* laserbt_driver_plugin(void);
//
// returning a description with factories for the devices it drives. The daemon dlopen()s the
// libraries named in its config (see drivers/README.md), so a lab adds its robot without
// rebuilding laserbt. The objects the factories create are C++ objects implementing
// drivers/camera.h, arm.h, gripper.h and feedback.h; a plugin must therefore be compiled
// against the same laserbt headers with the same compiler family and C++ standard library.
// Any change to those interfaces or to this struct bumps LASERBT_DRIVER_PLUGIN_ABI_VERSION.
//
// Factories receive the parameters from the config as key/value strings and the Clock that the
// device must stamp with (it outlives the device). On failure they return nullptr and write a
// message (NUL-terminated, truncated to `error_size`) into `error`; they never throw. Use
// laserbt::drivers::plugin::guardedCreate() below to turn C++ exceptions into that.

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <exception>

#include "core/clock.h"

namespace laserbt::drivers {
class Camera;
class Arm;
class Gripper;
class Feedback;
}  // namespace laserbt::drivers

/// The ABI version this laserbt was built with. abi_version is checked before anything else.
#define LASERBT_DRIVER_PLUGIN_ABI_VERSION 1u
/// Put before the entry point's definition so it stays visible with -fvisibility=hidden.
#define LASERBT_DRIVER_PLUGIN_EXPORT __attribute__((visibility("default")))
/// Name of the symbol every plugin exports.
#define LASERBT_DRIVER_PLUGIN_ENTRY "laserbt_driver_plugin"

extern "C" {

/// One configuration parameter, e.g. {"velocity_timeout_s", "0.1"}. Both strings are valid
/// only during the factory call.
struct laserbt_driver_param {
  const char* key;
  const char* value;
};

typedef laserbt::drivers::Camera* (*laserbt_create_camera_fn)(const laserbt_driver_param* params,
                                                              std::size_t param_count,
                                                              const laserbt::Clock* clock,
                                                              char* error, std::size_t error_size);
typedef laserbt::drivers::Arm* (*laserbt_create_arm_fn)(const laserbt_driver_param* params,
                                                        std::size_t param_count,
                                                        const laserbt::Clock* clock, char* error,
                                                        std::size_t error_size);
typedef laserbt::drivers::Gripper* (*laserbt_create_gripper_fn)(const laserbt_driver_param* params,
                                                                std::size_t param_count,
                                                                const laserbt::Clock* clock,
                                                                char* error,
                                                                std::size_t error_size);
typedef laserbt::drivers::Feedback* (*laserbt_create_feedback_fn)(
    const laserbt_driver_param* params, std::size_t param_count, const laserbt::Clock* clock,
    char* error, std::size_t error_size);

/// Version 1 of the plugin description. `abi_version` stays the first member in every future
/// version. A plugin that does not drive a kind of device leaves both its pointers null.
/// Objects are destroyed only through the matching destroy function of the same plugin.
struct laserbt_driver_plugin_v1 {
  std::uint32_t abi_version;  ///< LASERBT_DRIVER_PLUGIN_ABI_VERSION when the plugin was built
  const char* name;           ///< short identifier, e.g. "example"
  const char* description;    ///< one line for humans
  laserbt_create_camera_fn create_camera;
  void (*destroy_camera)(laserbt::drivers::Camera*);
  laserbt_create_arm_fn create_arm;
  void (*destroy_arm)(laserbt::drivers::Arm*);
  laserbt_create_gripper_fn create_gripper;
  void (*destroy_gripper)(laserbt::drivers::Gripper*);
  laserbt_create_feedback_fn create_feedback;
  void (*destroy_feedback)(laserbt::drivers::Feedback*);
};

/// Signature of the entry point.
typedef const laserbt_driver_plugin_v1* (*laserbt_driver_plugin_fn)(void);

}  // extern "C"

namespace laserbt::drivers::plugin {

/// Copies `message` into the factory's error buffer, truncating, always NUL-terminated.
inline void writeError(const char* message, char* error, std::size_t error_size) {
  if (error == nullptr || error_size == 0) return;
  const std::size_t n = std::min(std::strlen(message), error_size - 1);
  std::memcpy(error, message, n);
  error[n] = '\0';
}

/// Runs `make` (returning a pointer to a new device) and turns an exception into nullptr plus
/// its what() in `error`: the body of a factory that may be written in plain throwing C++.
template <class Make>
auto guardedCreate(Make&& make, char* error, std::size_t error_size) noexcept -> decltype(make()) {
  try {
    return make();
  } catch (const std::exception& e) {
    writeError(e.what(), error, error_size);
  } catch (...) {
    writeError("unknown exception", error, error_size);
  }
  return nullptr;
}

}  // namespace laserbt::drivers::plugin
