#include "drivers/plugin_loader.h"

#include <dlfcn.h>
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>
#include <utility>

#include "tests/drivers/drivers_test_support.h"
#include "tests/error_message.h"

namespace laserbt::drivers {
namespace {

// The message of the std::runtime_error that `call` throws ("" when it throws nothing).
template <class F>
std::string errorOf(F&& call) {
  return test_support::errorOf<std::runtime_error>(std::forward<F>(call));
}

bool isLoaded(const char* path) {
  void* h = dlopen(path, RTLD_NOW | RTLD_NOLOAD);
  if (h == nullptr) return false;
  dlclose(h);
  return true;
}

TEST(PluginLoader, LoadsExamplePlugin) {
  const PluginLibrary lib = PluginLibrary::load(LASERBT_EXAMPLE_PLUGIN);
  EXPECT_EQ(lib.name(), "example");
  EXPECT_NE(lib.description().find("test-pattern camera"), std::string::npos);
  EXPECT_EQ(lib.path(), LASERBT_EXAMPLE_PLUGIN);
  EXPECT_TRUE(lib.providesCamera());
  EXPECT_TRUE(lib.providesArm());
  EXPECT_TRUE(lib.providesGripper());
  EXPECT_TRUE(lib.providesFeedback());
}

TEST(PluginLoader, MissingLibraryNamesPathAndDlerror) {
  const std::string path = "/nonexistent/liblaserbt_no_such_driver.so";
  const std::string msg = errorOf([&] { PluginLibrary::load(path); });
  EXPECT_EQ(msg.rfind("cannot load driver plugin '" + path + "': ", 0), 0u) << msg;
  EXPECT_NE(msg.find("No such file or directory"), std::string::npos) << msg;
}

TEST(PluginLoader, MissingEntryPointNamesSymbol) {
  const std::string msg = errorOf([] { PluginLibrary::load(LASERBT_NO_ENTRY_PLUGIN); });
  EXPECT_EQ(msg.rfind(std::string("driver plugin '") + LASERBT_NO_ENTRY_PLUGIN +
                          "' has no entry point 'laserbt_driver_plugin': ",
                      0),
            0u)
      << msg;
  EXPECT_NE(msg.find("undefined symbol"), std::string::npos) << msg;
}

TEST(PluginLoader, WrongAbiVersionGivesBothNumbers) {
  const std::string msg = errorOf([] { PluginLibrary::load(LASERBT_WRONG_ABI_PLUGIN); });
  EXPECT_EQ(msg, std::string("driver plugin '") + LASERBT_WRONG_ABI_PLUGIN +
                     "' has ABI version 99, this laserbt expects 1");
}

TEST(PluginLoader, MissingDeviceNamesKindAndPlugin) {
  const PluginLibrary lib = PluginLibrary::load(LASERBT_EMPTY_PLUGIN);
  ManualClock clock;
  EXPECT_FALSE(lib.providesCamera());
  EXPECT_FALSE(lib.providesArm());
  const std::string prefix = std::string("driver plugin 'empty' (") + LASERBT_EMPTY_PLUGIN + ")";
  EXPECT_EQ(errorOf([&] { lib.createCamera({}, clock); }), prefix + " provides no camera");
  EXPECT_EQ(errorOf([&] { lib.createArm({}, clock); }), prefix + " provides no arm");
  EXPECT_EQ(errorOf([&] { lib.createGripper({}, clock); }), prefix + " provides no gripper");
  EXPECT_EQ(errorOf([&] { lib.createFeedback({}, clock); }),
            prefix + " provides no feedback device");
}

TEST(PluginLoader, FactoryErrorCarriesPluginMessage) {
  const PluginLibrary lib = PluginLibrary::load(LASERBT_EXAMPLE_PLUGIN);
  ManualClock clock;
  EXPECT_EQ(errorOf([&] {
              lib.createArm({{"joints", "6"}, {"max_velocty", "2"}}, clock);
            }),
            "driver plugin 'example' could not create an arm: unknown parameter 'max_velocty' "
            "(known: initial_position, joints, max_acceleration, max_position, max_velocity, "
            "min_position, velocity_timeout_s)");
  EXPECT_EQ(errorOf([&] {
              lib.createCamera({{"rate_hz", "fast"}}, clock);
            }),
            "driver plugin 'example' could not create a camera: parameter 'rate_hz': 'fast' is "
            "not a number");
  EXPECT_EQ(errorOf([&] {
              lib.createArm({{"max_velocity", "-1"}}, clock);
            }),
            "driver plugin 'example' could not create an arm: max_velocity must be > 0, got -1");
  EXPECT_EQ(errorOf([&] { lib.createFeedback({}, clock); }),
            "driver plugin 'example' could not create a feedback device: parameter 'log_file' "
            "is required");
}

TEST(PluginLoader, DeviceKeepsLibraryLoadedAfterPluginLibraryIsGone) {
  ASSERT_FALSE(isLoaded(LASERBT_EXAMPLE_PLUGIN));
  ManualClock clock;
  std::unique_ptr<Arm> arm;
  {
    const PluginLibrary lib = PluginLibrary::load(LASERBT_EXAMPLE_PLUGIN);
    EXPECT_TRUE(isLoaded(LASERBT_EXAMPLE_PLUGIN));
    arm = lib.createArm({{"joints", "2"}}, clock);
  }
  EXPECT_TRUE(isLoaded(LASERBT_EXAMPLE_PLUGIN));
  // Calling into the plugin's code still works.
  EXPECT_EQ(arm->info().joint_names, (std::vector<std::string>{"joint_1", "joint_2"}));
  EXPECT_EQ(arm->commandVelocities({{0.1, 0.0}, clock.now(), {}}), CommandStatus::kAccepted);
  arm.reset();
  EXPECT_FALSE(isLoaded(LASERBT_EXAMPLE_PLUGIN));
}

TEST(PluginLoader, CopiesShareTheLibrary) {
  std::optional<PluginLibrary> copy;
  {
    const PluginLibrary lib = PluginLibrary::load(LASERBT_EXAMPLE_PLUGIN);
    copy = lib;
  }
  EXPECT_TRUE(isLoaded(LASERBT_EXAMPLE_PLUGIN));
  EXPECT_EQ(copy->name(), "example");
  copy.reset();
  EXPECT_FALSE(isLoaded(LASERBT_EXAMPLE_PLUGIN));
}

}  // namespace
}  // namespace laserbt::drivers
