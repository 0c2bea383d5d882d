// Entry point of the example driver plugin: wires the example devices into the C ABI of
// drivers/plugin_abi.h. A lab's plugin for its own robot looks like this file.

#include "drivers/plugin_abi.h"
#include "drivers/plugin_params.h"
#include "drivers/plugins/example/example_arm.h"
#include "drivers/plugins/example/example_camera.h"
#include "drivers/plugins/example/example_feedback.h"
#include "drivers/plugins/example/example_gripper.h"

namespace {

using namespace laserbt::drivers;

// One factory per device: parse the parameters (rejecting unknown keys), build the device.
template <class Device, class Params>
Device* make(const laserbt_driver_param* params, std::size_t count, const laserbt::Clock* clock,
             char* error, std::size_t error_size) {
  return plugin::guardedCreate(
      [&]() -> Device* {
        if (clock == nullptr) throw std::invalid_argument("no clock given");
        plugin::Parameters p(params, count);
        const Params parsed = Params::fromParameters(p);
        p.rejectUnknown();
        return new Device(parsed, *clock);
      },
      error, error_size);
}

Camera* createCamera(const laserbt_driver_param* p, std::size_t n, const laserbt::Clock* c, char* e,
                     std::size_t es) {
  return make<example::ExampleCamera, example::ExampleCameraParams>(p, n, c, e, es);
}
Arm* createArm(const laserbt_driver_param* p, std::size_t n, const laserbt::Clock* c, char* e,
               std::size_t es) {
  return make<example::ExampleArm, example::ExampleArmParams>(p, n, c, e, es);
}
Gripper* createGripper(const laserbt_driver_param* p, std::size_t n, const laserbt::Clock* c,
                       char* e, std::size_t es) {
  return make<example::ExampleGripper, example::ExampleGripperParams>(p, n, c, e, es);
}
Feedback* createFeedback(const laserbt_driver_param* p, std::size_t n, const laserbt::Clock* c,
                         char* e, std::size_t es) {
  return make<example::ExampleFeedback, example::ExampleFeedbackParams>(p, n, c, e, es);
}

const laserbt_driver_plugin_v1 kPlugin = {
    LASERBT_DRIVER_PLUGIN_ABI_VERSION,
    "example",
    "kinematic example arm and gripper, test-pattern camera, feedback to a text file",
    &createCamera,
    [](Camera* d) { delete d; },
    &createArm,
    [](Arm* d) { delete d; },
    &createGripper,
    [](Gripper* d) { delete d; },
    &createFeedback,
    [](Feedback* d) { delete d; },
};

}  // namespace

extern "C" LASERBT_DRIVER_PLUGIN_EXPORT const laserbt_driver_plugin_v1* laserbt_driver_plugin() {
  return &kPlugin;
}
