// A valid driver plugin that drives nothing: every factory is null.
#include "drivers/plugin_abi.h"

namespace {
const laserbt_driver_plugin_v1 kPlugin = {LASERBT_DRIVER_PLUGIN_ABI_VERSION,
                                          "empty",
                                          "drives no device",
                                          nullptr,
                                          nullptr,
                                          nullptr,
                                          nullptr,
                                          nullptr,
                                          nullptr,
                                          nullptr,
                                          nullptr};
}  // namespace

extern "C" LASERBT_DRIVER_PLUGIN_EXPORT const laserbt_driver_plugin_v1* laserbt_driver_plugin() {
  return &kPlugin;
}
