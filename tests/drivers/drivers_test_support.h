#pragma once
// Shared helpers of the driver tests: a scratch directory per test and the example plugin.

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "drivers/plugin_loader.h"
#include "tests/scratch_dir.h"

namespace laserbt::drivers::testing {

using test_support::ScratchDir;  // a fresh directory per test (tests/scratch_dir.h)

inline PluginLibrary examplePlugin() { return PluginLibrary::load(LASERBT_EXAMPLE_PLUGIN); }

}  // namespace laserbt::drivers::testing
