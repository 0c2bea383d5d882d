#pragma once
// The daemon's human-readable log: levelled lines stamped on the daemon's Clock, written to a
// stream (stderr in production) and kept in a ring buffer that the control API serves (/log).

#include <cstddef>
#include <deque>
#include <mutex>
#include <ostream>
#include <string>
#include <vector>

#include "core/clock.h"

namespace laserbt::daemon {

enum class LogLevel { kDebug, kInfo, kWarning, kError };

/// "DEBUG", "INFO", "WARN", "ERROR".
const char* toString(LogLevel level);

struct LoggerParams {
  std::size_t capacity = 1000;           ///< lines kept for /log (oldest dropped first), > 0
  LogLevel min_level = LogLevel::kInfo;  ///< lines below this are dropped
};

/// Thread-safe. Lines look like "[    12.345 s] WARN  camera silent for 0.600 s".
class Logger {
 public:
  /// `out` may be null (ring buffer only); it and `clock` must outlive the logger. Throws
  /// std::invalid_argument for capacity 0.
  Logger(const Clock& clock, std::ostream* out, LoggerParams params = {});

  void log(LogLevel level, const std::string& message);
  void info(const std::string& message) { log(LogLevel::kInfo, message); }
  void warn(const std::string& message) { log(LogLevel::kWarning, message); }
  void error(const std::string& message) { log(LogLevel::kError, message); }

  /// The newest `max` lines, oldest first.
  std::vector<std::string> recent(std::size_t max) const;

 private:
  const Clock& clock_;
  std::ostream* out_;
  LoggerParams params_;
  mutable std::mutex mutex_;
  std::deque<std::string> lines_;
};

}  // namespace laserbt::daemon
