#include "apps/daemon/logger.h"

#include <cstdio>
#include <stdexcept>

namespace laserbt::daemon {

const char* toString(LogLevel level) {
  switch (level) {
    case LogLevel::kDebug:
      return "DEBUG";
    case LogLevel::kInfo:
      return "INFO";
    case LogLevel::kWarning:
      return "WARN";
    case LogLevel::kError:
      return "ERROR";
  }
  return "?";
}

Logger::Logger(const Clock& clock, std::ostream* out, LoggerParams params)
    : clock_(clock), out_(out), params_(params) {
  if (params_.capacity == 0) throw std::invalid_argument("logger capacity must be > 0, not 0");
}

void Logger::log(LogLevel level, const std::string& message) {
  if (level < params_.min_level) return;
  char stamp[48];
  std::snprintf(stamp, sizeof stamp, "[%10.3f s] %-5s ", toSeconds(clock_.now()), toString(level));
  std::string line = stamp + message;
  std::lock_guard lock(mutex_);
  if (out_ != nullptr) *out_ << line << '\n' << std::flush;
  lines_.push_back(std::move(line));
  while (lines_.size() > params_.capacity) lines_.pop_front();
}

std::vector<std::string> Logger::recent(std::size_t max) const {
  std::lock_guard lock(mutex_);
  const std::size_t n = std::min(max, lines_.size());
  return {lines_.end() - static_cast<std::ptrdiff_t>(n), lines_.end()};
}

}  // namespace laserbt::daemon
