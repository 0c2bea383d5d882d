#pragma once
// Test helper shared by the test folders: the message of the exception a call throws.

#include <stdexcept>
#include <string>
#include <utility>

namespace laserbt::test_support {

/// Message of the `E` (std::invalid_argument unless given) thrown by `call`, or "" when
/// nothing was thrown. Other exceptions pass through, so a wrong type fails the test loudly.
template <class E = std::invalid_argument, class F>
std::string errorOf(F&& call) {
  try {
    std::forward<F>(call)();
  } catch (const E& e) {
    return e.what();
  }
  return "";
}

}  // namespace laserbt::test_support
