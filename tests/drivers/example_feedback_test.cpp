// The example plugin's feedback device (a text log) through the Feedback interface.
#include <gtest/gtest.h>

#include <chrono>
#include <fstream>
#include <sstream>

#include "tests/drivers/drivers_test_support.h"

namespace laserbt::drivers {
namespace {

TEST(ExampleFeedback, AppendsStampedLines) {
  testing::ScratchDir dir;
  const std::string log = (dir.path() / "feedback.log").string();
  ManualClock clock(Timestamp{1000});
  {
    const auto fb = testing::examplePlugin().createFeedback({{"log_file", log}}, clock);
    fb->beep(BeepKind::kConfirm);
    clock.advance(std::chrono::nanoseconds(500));
    fb->say("target set");
  }
  std::ifstream in(log);
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_EQ(text.str(), "1000 beep confirm\n1500 say target set\n");
}

TEST(ExampleFeedback, UnopenableLogIsNamed) {
  ManualClock clock;
  try {
    testing::examplePlugin().createFeedback({{"log_file", "/nonexistent/dir/x.log"}}, clock);
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(),
                 "driver plugin 'example' could not create a feedback device: cannot open "
                 "log_file '/nonexistent/dir/x.log'");
  }
}

}  // namespace
}  // namespace laserbt::drivers
