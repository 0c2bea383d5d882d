#pragma once
// Test helper: the message of the std::invalid_argument a call throws.

#include <stdexcept>
#include <string>
#include <utility>

namespace laserbt::perception::testing {

/// Message of the std::invalid_argument thrown by `make`, or "" when nothing was thrown.
template <typename F>
std::string errorOf(F&& make) {
  try {
    std::forward<F>(make)();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

}  // namespace laserbt::perception::testing
