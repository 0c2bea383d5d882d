// The daemon's human-readable log: format, levels, ring buffer.

#include "apps/daemon/logger.h"

#include <gtest/gtest.h>

#include <sstream>

namespace laserbt::daemon {
namespace {

using namespace std::chrono_literals;

TEST(LoggerTest, LinesCarryClockTimeAndLevel) {
  ManualClock clock(Timestamp{12'345'000'000});
  std::ostringstream out;
  Logger log(clock, &out);
  log.warn("camera silent");
  EXPECT_EQ(out.str(), "[    12.345 s] WARN  camera silent\n");
  ASSERT_EQ(log.recent(10).size(), 1u);
  EXPECT_EQ(log.recent(10)[0], "[    12.345 s] WARN  camera silent");
}

TEST(LoggerTest, DropsLinesBelowMinLevel) {
  ManualClock clock;
  LoggerParams p;
  p.min_level = LogLevel::kWarning;
  Logger log(clock, nullptr, p);
  log.info("ignored");
  log.error("kept");
  ASSERT_EQ(log.recent(10).size(), 1u);
  EXPECT_NE(log.recent(10)[0].find("ERROR kept"), std::string::npos);
}

TEST(LoggerTest, RingBufferKeepsNewest) {
  ManualClock clock;
  LoggerParams p;
  p.capacity = 3;
  Logger log(clock, nullptr, p);
  for (int i = 0; i < 5; ++i) log.info("line " + std::to_string(i));
  const auto lines = log.recent(10);
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_NE(lines.front().find("line 2"), std::string::npos);
  EXPECT_NE(lines.back().find("line 4"), std::string::npos);
  EXPECT_EQ(log.recent(1).size(), 1u);
  EXPECT_NE(log.recent(1)[0].find("line 4"), std::string::npos);
}

TEST(LoggerTest, ZeroCapacityIsRefused) {
  ManualClock clock;
  LoggerParams p;
  p.capacity = 0;
  try {
    Logger log(clock, nullptr, p);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "logger capacity must be > 0, not 0");
  }
}

}  // namespace
}  // namespace laserbt::daemon
