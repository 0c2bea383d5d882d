#pragma once
// Shared helpers of the driver tests: a scratch directory per test and the example plugin.

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "drivers/plugin_loader.h"

namespace laserbt::drivers::testing {

/// A fresh directory under the GoogleTest temp dir, named after the running test, removed at
/// the end of the test.
class ScratchDir {
 public:
  ScratchDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = std::filesystem::path(::testing::TempDir()) /
            ("laserbt_drivers_" + std::string(info->test_suite_name()) + "_" + info->name());
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~ScratchDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

inline PluginLibrary examplePlugin() { return PluginLibrary::load(LASERBT_EXAMPLE_PLUGIN); }

}  // namespace laserbt::drivers::testing
