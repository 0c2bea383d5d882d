// A driver plugin built for a future ABI: the loader must refuse it before using anything else.
#include "drivers/plugin_abi.h"

namespace {
const laserbt_driver_plugin_v1 kPlugin = {99u,     "future", "from a future laserbt",
                                          nullptr, nullptr,  nullptr,
                                          nullptr, nullptr,  nullptr,
                                          nullptr, nullptr};
}  // namespace

extern "C" LASERBT_DRIVER_PLUGIN_EXPORT const laserbt_driver_plugin_v1* laserbt_driver_plugin() {
  return &kPlugin;
}
