#pragma once
// Test helper shared by the test folders: a scratch directory per test.

#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <system_error>

namespace laserbt::test_support {

/// A fresh directory under the GoogleTest temp dir, named after the running test (so tests run
/// in parallel by ctest never share one), removed at the end of the test.
class ScratchDir {
 public:
  ScratchDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = std::filesystem::path(::testing::TempDir()) /
            ("laserbt_" + std::string(info->test_suite_name()) + "_" + info->name());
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

}  // namespace laserbt::test_support
