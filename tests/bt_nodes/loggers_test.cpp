// Loggers: the console text of a small run, and the CSV transition log read back.

#include "bt_nodes/loggers.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "tests/bt_nodes/bt_test_support.h"

namespace laserbt::bt {
namespace {

namespace fs = std::filesystem;
using testing::Harness;

class LoggersTest : public ::testing::Test {
 protected:
  LoggersTest() {
    dir_ = fs::temp_directory_path() /
           ("laserbt_loggers_test_" + std::to_string(::getpid()) + "_" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::create_directories(dir_);
  }
  ~LoggersTest() override { fs::remove_all(dir_); }
  fs::path file(const std::string& name) const { return dir_ / name; }
  static void write(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }
  static std::string errorOf(const fs::path& p) {
    try {
      readTransitionLog(p);
    } catch (const std::runtime_error& e) {
      return e.what();
    }
    return "no error";
  }

  Harness h;
  fs::path dir_;
};

// Observers cannot be removed from a tree, so every stream and logger here outlives its tree.

TEST_F(LoggersTest, ConsoleLoggerPrintsEveryStatusChange) {
  std::ostringstream out;
  auto tree = h.build(R"(<Sequence><Sleep name="nap" msec="500"/><AlwaysSuccess/></Sequence>)");
  ConsoleLogger logger(tree, out);
  EXPECT_EQ(tree.tickOnce(), NodeStatus::Running);
  h.setMs(500);
  EXPECT_EQ(tree.tickOnce(), NodeStatus::Success);
  EXPECT_EQ(out.str(),
            "[   0.000 s] Main/Sequence/nap  IDLE -> RUNNING\n"
            "[   0.000 s] Main/Sequence  IDLE -> RUNNING\n"
            "[   0.500 s] Main/Sequence/nap  RUNNING -> SUCCESS\n"
            "[   0.500 s] Main/Sequence/AlwaysSuccess  IDLE -> SUCCESS\n"
            "[   0.500 s] Main/Sequence/nap  SUCCESS -> IDLE\n"
            "[   0.500 s] Main/Sequence/AlwaysSuccess  SUCCESS -> IDLE\n"
            "[   0.500 s] Main/Sequence  RUNNING -> SUCCESS\n");
}

TEST_F(LoggersTest, ConsoleLoggerShowsHaltsAndSkips) {
  std::ostringstream out;
  auto tree = h.build(R"(<Sequence>
      <AlwaysSuccess name="skipped" _skipIf="true"/><Sleep name="nap" msec="100"/>
    </Sequence>)");
  ConsoleLogger logger(tree, out);
  h.setMs(1250);
  tree.tickOnce();
  out.str("");
  h.setMs(1300);
  tree.haltTree();
  EXPECT_EQ(out.str(),
            "[   1.300 s] Main/Sequence/skipped  SKIPPED -> IDLE\n"
            "[   1.300 s] Main/Sequence/nap  RUNNING -> IDLE\n"
            "[   1.300 s] Main/Sequence  RUNNING -> IDLE\n");
}

// Records the same changes as the file logger, for comparison.
[[nodiscard]] Subscription recordTransitions(Tree& tree, std::vector<Transition>& out) {
  return tree.addObserver([&out](const StatusChange& c) {
    out.push_back({toSeconds(c.time), c.node->path(), c.from, c.to});
  });
}

void expectSame(const std::vector<Transition>& got, const std::vector<Transition>& want) {
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t i = 0; i < got.size(); ++i) {
    EXPECT_DOUBLE_EQ(got[i].time_s, want[i].time_s) << i;
    EXPECT_EQ(got[i].path, want[i].path) << i;
    EXPECT_EQ(got[i].from, want[i].from) << i;
    EXPECT_EQ(got[i].to, want[i].to) << i;
  }
}

TEST_F(LoggersTest, TransitionLogReadsBackIdentically) {
  std::vector<Transition> expected;
  auto tree = h.build(R"(<Sequence name='plan, then "go"'>
      <Sleep name="a,b" msec="250"/>
      <AlwaysFailure name='say "no"' _skipIf="false"/>
      <AlwaysSuccess name="never"/>
    </Sequence>)");
  const auto recording = recordTransitions(tree, expected);
  const fs::path log = file("run.csv");
  {
    FileTransitionLogger logger(tree, log);
    h.setMs(1);
    tree.tickOnce();
    h.clock.advance(std::chrono::microseconds(250'000));
    tree.tickOnce();
    h.setMs(3000);
    tree.tickOnce();
    tree.haltTree();
  }
  ASSERT_GE(expected.size(), 8u);
  const auto got = readTransitionLog(log);
  expectSame(got, expected);
  EXPECT_EQ(got.front().path, "Main/plan, then \"go\"/a,b");
  EXPECT_DOUBLE_EQ(got.front().time_s, 0.001);
  std::ifstream in(log);
  std::string header;
  std::getline(in, header);
  EXPECT_EQ(header, "time_s,path,from,to");
}

TEST_F(LoggersTest, TransitionLogKeepsPathsWithLineBreaks) {
  std::vector<Transition> expected;
  auto tree = h.build(R"(<AlwaysSuccess name="two&#10;lines"/>)");
  const auto recording = recordTransitions(tree, expected);
  const fs::path log = file("newline.csv");
  {
    FileTransitionLogger logger(tree, log);
    tree.tickOnce();
    tree.haltTree();  // back to IDLE while the logger lives
  }
  ASSERT_EQ(expected.size(), 2u);
  ASSERT_EQ(expected[0].path, "Main/two\nlines");
  std::vector<Transition> got;
  EXPECT_NO_THROW(got = readTransitionLog(log));
  expectSame(got, expected);
}

TEST_F(LoggersTest, FlushMakesLinesVisibleBeforeTheLoggerEnds) {
  auto tree = h.build("<AlwaysSuccess/>");
  const fs::path log = file("flush.csv");
  FileTransitionLogger logger(tree, log);
  tree.tickOnce();
  logger.flush();
  const auto got = readTransitionLog(log);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].path, "Main/AlwaysSuccess");
  EXPECT_EQ(got[0].to, NodeStatus::Success);
  tree.haltTree();  // back to IDLE while the logger lives
}

TEST_F(LoggersTest, UnwritableLogThrows) {
  auto tree = h.build("<AlwaysSuccess/>");
  const fs::path bad = file("no_such_folder") / "log.csv";
  try {
    FileTransitionLogger logger(tree, bad);
    FAIL() << "expected std::runtime_error";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), "cannot write transition log '" + bad.string() + "'");
  }
}

TEST_F(LoggersTest, MalformedLogNamesFileAndLine) {
  const fs::path p = file("bad.csv");
  write(p, "time_s,path,from,to\n0.5,Main/A,IDLE,RUNNING\n0.6,Main/A,RUNNING\n");
  EXPECT_EQ(errorOf(p), p.string() + ":3: expected 4 fields: time_s,path,from,to");
  write(p, "time_s,path,from,to\n0.5,Main/A,IDLE,RUNNING\n\n0.7,Main/A,RUNNING,DONE\n");
  EXPECT_EQ(errorOf(p), p.string() + ":4: unknown status 'DONE'");
  write(p, "time_s,path,from,to\nsoon,Main/A,IDLE,RUNNING\n");
  EXPECT_EQ(errorOf(p), p.string() + ":2: 'soon' is not a valid double");
  write(p, "time_s,path,from,to\n0.5,\"Main/A,IDLE,RUNNING\n");
  EXPECT_EQ(errorOf(p), p.string() + ":2: expected 4 fields: time_s,path,from,to");
  write(p, "when,what\n");
  EXPECT_EQ(errorOf(p), p.string() + ":1: not a transition log (header is 'when,what')");
  EXPECT_EQ(errorOf(file("missing.csv")),
            "cannot read transition log '" + file("missing.csv").string() + "'");
}

}  // namespace
}  // namespace laserbt::bt

namespace laserbt::bt {
namespace {

// Regression: a logger destroyed before its tree left a dangling observer behind.
TEST(LoggersLifetimeTest, LoggerDestroyedBeforeTreeUnsubscribes) {
  NodeRegistry registry;
  registerBuiltinNodes(registry);
  ManualClock clock;
  XmlLoader loader(registry);
  Tree tree = loader.buildFromText(R"(<root BTCPP_format="4"><BehaviorTree ID="M">
    <Sequence><Sleep msec="10"/><AlwaysSuccess/></Sequence></BehaviorTree></root>)", clock);
  std::size_t calls = 0;
  {
    auto out = std::make_unique<std::ostringstream>();
    ConsoleLogger logger(tree, *out);
    const Subscription counting = tree.addObserver([&calls](const StatusChange&) { ++calls; });
    tree.tickOnce();
    EXPECT_NE(out->str().find("Sleep  IDLE -> RUNNING"), std::string::npos);
  }
  const std::size_t before = calls;
  EXPECT_GT(before, 0u);
  clock.advance(std::chrono::milliseconds(10));
  EXPECT_EQ(tree.tickOnce(), NodeStatus::Success);  // would write to the destroyed stream
  EXPECT_EQ(calls, before);
}

TEST(LoggersLifetimeTest, SubscriptionOutlivingTheTreeIsHarmless) {
  NodeRegistry registry;
  registerBuiltinNodes(registry);
  ManualClock clock;
  XmlLoader loader(registry);
  Subscription kept;
  {
    Tree tree = loader.buildFromText(
        R"(<root BTCPP_format="4"><BehaviorTree ID="M"><AlwaysSuccess/></BehaviorTree></root>)", clock);
    kept = tree.addObserver([](const StatusChange&) {});
  }
  kept.reset();  // the tree is gone; nothing to remove, nothing to crash
  SUCCEED();
}

}  // namespace
}  // namespace laserbt::bt
