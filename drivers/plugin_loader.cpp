#include "drivers/plugin_loader.h"

#include <dlfcn.h>

#include <array>
#include <cstring>
#include <stdexcept>
#include <utility>
#include <vector>

#include "drivers/plugin_abi.h"

namespace laserbt::drivers {
namespace detail {

/// The dlopen handle and the plugin's description; dlclose() when the last owner goes.
struct LoadedLibrary {
  void* handle = nullptr;
  const laserbt_driver_plugin_v1* plugin = nullptr;
  std::filesystem::path path;
  std::string name;
  std::string description;

  LoadedLibrary() = default;
  LoadedLibrary(const LoadedLibrary&) = delete;
  LoadedLibrary& operator=(const LoadedLibrary&) = delete;
  ~LoadedLibrary() {
    if (handle != nullptr) dlclose(handle);
  }
};

}  // namespace detail

namespace {

using Library = std::shared_ptr<const detail::LoadedLibrary>;

std::string dlerrorText() {
  const char* e = dlerror();
  return e == nullptr ? std::string("unknown dlerror") : std::string(e);
}

// Device wrappers: forward every call to the plugin's object, destroy it with the plugin's own
// destroy function, and keep the library mapped until then (lib_ is destroyed last).

class PluginCamera final : public Camera {
 public:
  PluginCamera(Library lib, Camera* impl) : lib_(std::move(lib)), impl_(impl) {}
  ~PluginCamera() override { lib_->plugin->destroy_camera(impl_); }
  std::optional<RgbdFrame> grab(Duration timeout) override { return impl_->grab(timeout); }
  CameraInfo info() const override { return impl_->info(); }

 private:
  Library lib_;
  Camera* impl_;
};

class PluginArm final : public Arm {
 public:
  PluginArm(Library lib, Arm* impl) : lib_(std::move(lib)), impl_(impl) {}
  ~PluginArm() override { lib_->plugin->destroy_arm(impl_); }
  ArmInfo info() const override { return impl_->info(); }
  void readState(JointState& out) override { impl_->readState(out); }
  CommandStatus commandPositions(const JointPositionCommand& c) override {
    return impl_->commandPositions(c);
  }
  CommandStatus commandVelocities(const JointVelocityCommand& c) override {
    return impl_->commandVelocities(c);
  }
  CommandStatus commandTrajectory(const JointTrajectory& t) override {
    return impl_->commandTrajectory(t);
  }
  void stop() override { impl_->stop(); }
  ArmActivity activity() override { return impl_->activity(); }
  Fault fault() override { return impl_->fault(); }
  CommandStatus clearFault() override { return impl_->clearFault(); }

 private:
  Library lib_;
  Arm* impl_;
};

class PluginGripper final : public Gripper {
 public:
  PluginGripper(Library lib, Gripper* impl) : lib_(std::move(lib)), impl_(impl) {}
  ~PluginGripper() override { lib_->plugin->destroy_gripper(impl_); }
  GripperInfo info() const override { return impl_->info(); }
  CommandStatus open() override { return impl_->open(); }
  CommandStatus close(double effort) override { return impl_->close(effort); }
  GripperState state() override { return impl_->state(); }
  Fault fault() override { return impl_->fault(); }
  CommandStatus clearFault() override { return impl_->clearFault(); }

 private:
  Library lib_;
  Gripper* impl_;
};

class PluginFeedback final : public Feedback {
 public:
  PluginFeedback(Library lib, Feedback* impl) : lib_(std::move(lib)), impl_(impl) {}
  ~PluginFeedback() override { lib_->plugin->destroy_feedback(impl_); }
  void beep(BeepKind kind) override { impl_->beep(kind); }
  void say(std::string_view word) override { impl_->say(word); }

 private:
  Library lib_;
  Feedback* impl_;
};

std::string label(const detail::LoadedLibrary& lib) {
  return "driver plugin '" + lib.name + "' (" + lib.path.string() + ")";
}

// Calls a factory with the parameters flattened to C strings; wraps the result.
template <class Device, class Wrapper, class Create, class Destroy>
std::unique_ptr<Device> create(const Library& lib, Create create_fn, Destroy destroy_fn,
                               const char* kind, const ParameterMap& params, const Clock& clock) {
  if (create_fn == nullptr || destroy_fn == nullptr) {
    throw std::runtime_error(label(*lib) + " provides no " + kind);
  }
  std::vector<laserbt_driver_param> flat;
  flat.reserve(params.size());
  for (const auto& [key, value] : params) flat.push_back({key.c_str(), value.c_str()});
  std::array<char, 1024> error{};
  Device* impl = create_fn(flat.data(), flat.size(), &clock, error.data(), error.size());
  if (impl == nullptr) {
    error.back() = '\0';
    const std::string message = error[0] != '\0' ? error.data() : "no reason given";
    throw std::runtime_error("driver plugin '" + lib->name + "' could not create " +
                             (kind[0] == 'a' ? "an " : "a ") + kind + ": " + message);
  }
  return std::make_unique<Wrapper>(lib, impl);
}

}  // namespace

PluginLibrary PluginLibrary::load(const std::filesystem::path& path) {
  auto lib = std::make_shared<detail::LoadedLibrary>();
  lib->path = path;
  dlerror();  // clear a stale error
  lib->handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (lib->handle == nullptr) {
    throw std::runtime_error("cannot load driver plugin '" + path.string() + "': " + dlerrorText());
  }
  dlerror();
  void* symbol = dlsym(lib->handle, LASERBT_DRIVER_PLUGIN_ENTRY);
  if (symbol == nullptr) {
    throw std::runtime_error("driver plugin '" + path.string() + "' has no entry point '" +
                             LASERBT_DRIVER_PLUGIN_ENTRY + "': " + dlerrorText());
  }
  laserbt_driver_plugin_fn entry = nullptr;
  static_assert(sizeof(entry) == sizeof(symbol));
  std::memcpy(&entry, &symbol, sizeof(entry));  // POSIX guarantees this conversion works
  lib->plugin = entry();
  if (lib->plugin == nullptr) {
    throw std::runtime_error("driver plugin '" + path.string() +
                             "' returned no plugin description");
  }
  if (lib->plugin->abi_version != LASERBT_DRIVER_PLUGIN_ABI_VERSION) {
    throw std::runtime_error("driver plugin '" + path.string() + "' has ABI version " +
                             std::to_string(lib->plugin->abi_version) + ", this laserbt expects " +
                             std::to_string(LASERBT_DRIVER_PLUGIN_ABI_VERSION));
  }
  if (lib->plugin->name == nullptr || lib->plugin->name[0] == '\0') {
    throw std::runtime_error("driver plugin '" + path.string() + "' has no name");
  }
  lib->name = lib->plugin->name;
  lib->description = lib->plugin->description != nullptr ? lib->plugin->description : "";
  return PluginLibrary(std::move(lib));
}

PluginLibrary::PluginLibrary(std::shared_ptr<const detail::LoadedLibrary> lib)
    : lib_(std::move(lib)) {}

const std::string& PluginLibrary::name() const { return lib_->name; }
const std::string& PluginLibrary::description() const { return lib_->description; }
const std::filesystem::path& PluginLibrary::path() const { return lib_->path; }

bool PluginLibrary::providesCamera() const {
  return lib_->plugin->create_camera != nullptr && lib_->plugin->destroy_camera != nullptr;
}
bool PluginLibrary::providesArm() const {
  return lib_->plugin->create_arm != nullptr && lib_->plugin->destroy_arm != nullptr;
}
bool PluginLibrary::providesGripper() const {
  return lib_->plugin->create_gripper != nullptr && lib_->plugin->destroy_gripper != nullptr;
}
bool PluginLibrary::providesFeedback() const {
  return lib_->plugin->create_feedback != nullptr && lib_->plugin->destroy_feedback != nullptr;
}

std::unique_ptr<Camera> PluginLibrary::createCamera(const ParameterMap& params,
                                                    const Clock& clock) const {
  return create<Camera, PluginCamera>(lib_, lib_->plugin->create_camera,
                                      lib_->plugin->destroy_camera, "camera", params, clock);
}
std::unique_ptr<Arm> PluginLibrary::createArm(const ParameterMap& params,
                                              const Clock& clock) const {
  return create<Arm, PluginArm>(lib_, lib_->plugin->create_arm, lib_->plugin->destroy_arm, "arm",
                                params, clock);
}
std::unique_ptr<Gripper> PluginLibrary::createGripper(const ParameterMap& params,
                                                      const Clock& clock) const {
  return create<Gripper, PluginGripper>(lib_, lib_->plugin->create_gripper,
                                        lib_->plugin->destroy_gripper, "gripper", params, clock);
}
std::unique_ptr<Feedback> PluginLibrary::createFeedback(const ParameterMap& params,
                                                        const Clock& clock) const {
  return create<Feedback, PluginFeedback>(lib_, lib_->plugin->create_feedback,
                                          lib_->plugin->destroy_feedback, "feedback device", params,
                                          clock);
}

}  // namespace laserbt::drivers
