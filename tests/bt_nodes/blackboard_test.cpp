// Blackboard: typed entries and their conversions, SubTree scopes, root access, thread safety.

#include "bt_nodes/blackboard.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cstdint>
#include <string>
#include <thread>
#include <vector>

#include "bt_nodes/tree.h"
#include "tests/bt_nodes/bt_test_support.h"

namespace laserbt::bt {
namespace {

using testing::Harness;

// ---- typed entries ----

TEST(BlackboardEntryTest, UntypedEntryKeepsTheValueAsWritten) {
  Entry e(&typeInfo<AnyType>());
  EXPECT_FALSE(e.hasValue());
  std::string error;
  EXPECT_EQ(e.get<int>(&error), std::nullopt);
  EXPECT_EQ(error, "the entry has no value yet");
  EXPECT_TRUE(e.set(std::string("12")));
  EXPECT_EQ(e.get<std::string>(), "12");
  EXPECT_EQ(e.get<int>(), 12);
  EXPECT_EQ(e.get<double>(), 12.0);
  EXPECT_EQ(e.sequence(), 1u);
  EXPECT_TRUE(e.set(2.5));
  EXPECT_EQ(e.get<double>(), 2.5);
  EXPECT_EQ(e.sequence(), 2u);
}

TEST(BlackboardEntryTest, TypedEntryParsesText) {
  Entry i(&typeInfo<int>());
  EXPECT_TRUE(i.set(std::string("-17")));
  const std::any v = i.getAny();
  ASSERT_NE(std::any_cast<int>(&v), nullptr);  // stored as int, not as text
  EXPECT_EQ(std::any_cast<int>(v), -17);

  Entry d(&typeInfo<double>());
  EXPECT_TRUE(d.set(std::string("0.25")));
  EXPECT_EQ(d.get<double>(), 0.25);

  Entry b(&typeInfo<bool>());
  EXPECT_TRUE(b.set(std::string("true")));
  EXPECT_EQ(b.get<bool>(), true);
  EXPECT_TRUE(b.set(std::string("0")));
  EXPECT_EQ(b.get<bool>(), false);

  Entry v3(&typeInfo<Vector3>());
  EXPECT_TRUE(v3.set(std::string("1;2.5;-3")));
  EXPECT_EQ(v3.get<Vector3>(), (Vector3{1.0, 2.5, -3.0}));

  Entry p(&typeInfo<Pose>());
  EXPECT_TRUE(p.set(std::string("0.4;0.1;0.2")));
  EXPECT_EQ(p.get<Pose>(), (Pose{{0.4, 0.1, 0.2}, 1.0, 0.0, 0.0, 0.0}));
}

TEST(BlackboardEntryTest, NumbersConvertWhenExact) {
  Entry i(&typeInfo<int>());
  EXPECT_TRUE(i.set(3.0));
  EXPECT_EQ(i.get<int>(), 3);
  Entry d(&typeInfo<double>());
  EXPECT_TRUE(d.set(4));
  EXPECT_EQ(d.get<double>(), 4.0);
  Entry b(&typeInfo<bool>());
  EXPECT_TRUE(b.set(1));
  EXPECT_EQ(b.get<bool>(), true);
  Entry s(&typeInfo<std::string>());
  EXPECT_TRUE(s.set(7));
  EXPECT_EQ(s.get<std::string>(), "7");
  // Reading converts too.
  Entry any(&typeInfo<AnyType>());
  any.set(2.0);
  EXPECT_EQ(any.get<int>(), 2);
  any.set(std::int64_t{5});
  EXPECT_EQ(any.get<int>(), 5);
  EXPECT_EQ(any.get<double>(), 5.0);
}

TEST(BlackboardEntryTest, TypedEntryRefusesWithAMessage) {
  std::string error;
  Entry i(&typeInfo<int>());
  EXPECT_FALSE(i.set(2.5, &error));
  EXPECT_EQ(error, "a value of type double cannot be stored in an entry of type int");
  EXPECT_FALSE(i.set(std::string("abc"), &error));
  EXPECT_EQ(error, "'abc' is not a valid int");
  EXPECT_FALSE(i.set(Vector3{}, &error));
  EXPECT_EQ(error, "a value of type Vector3 cannot be stored in an entry of type int");
  EXPECT_FALSE(i.hasValue());  // refused writes change nothing
  EXPECT_EQ(i.sequence(), 0u);

  Entry b(&typeInfo<bool>());
  EXPECT_FALSE(b.set(2, &error));
  EXPECT_EQ(error, "a value of type int cannot be stored in an entry of type bool");
  Entry v(&typeInfo<Vector3>());
  EXPECT_FALSE(v.set(std::string("1;2"), &error));
  EXPECT_EQ(error, "'1;2' is not a valid Vector3 (x;y;z)");
}

TEST(BlackboardEntryTest, ReadingRefusesInexactConversionsWithAMessage) {
  Entry any(&typeInfo<AnyType>());
  any.set(2.5);
  std::string error;
  EXPECT_EQ(any.get<int>(&error), std::nullopt);
  EXPECT_EQ(error, "cannot convert a value of type double to int");
  EXPECT_EQ(any.get<Vector3>(&error), std::nullopt);
  EXPECT_EQ(error, "cannot convert a value of type double to Vector3");
  any.set(std::string("north"));
  EXPECT_EQ(any.get<double>(&error), std::nullopt);
  EXPECT_EQ(error, "'north' is not a valid double");
}

TEST(BlackboardTest, SetAndGetByKey) {
  auto bb = Blackboard::create();
  EXPECT_EQ(bb->getEntry("x"), nullptr);
  EXPECT_EQ(bb->get<int>("x"), std::nullopt);
  bb->set("x", 5);
  EXPECT_EQ(bb->get<int>("x"), 5);
  EXPECT_EQ(bb->get<std::string>("x"), "5");
  bb->set("b", std::string("x"));
  EXPECT_EQ(bb->localKeys(), (std::vector<std::string>{"b", "x"}));
}

TEST(BlackboardTest, TypedKeyRefusesOtherTypes) {
  auto bb = Blackboard::create();
  bb->getOrCreateEntry("n", typeInfo<int>());
  try {
    bb->set("n", std::string("many"));
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "blackboard key 'n': 'many' is not a valid int");
  }
  try {
    bb->getOrCreateEntry("n", typeInfo<double>());
    FAIL() << "expected std::logic_error";
  } catch (const std::logic_error& e) {
    EXPECT_STREQ(e.what(), "blackboard key 'n' has type int, not double");
  }
  // An untyped request returns the typed entry.
  EXPECT_EQ(&bb->getOrCreateEntry("n", typeInfo<AnyType>()), bb->getEntry("n"));
}

TEST(BlackboardTest, ChildScopesArePrivateUnlessRemapped) {
  auto root = Blackboard::create();
  auto child = Blackboard::create(root);
  child->set("x", 1);
  EXPECT_EQ(root->getEntry("x"), nullptr);
  child->addRemapping("inner", "outer");
  child->set("inner", 2);
  EXPECT_EQ(root->get<int>("outer"), 2);
  EXPECT_EQ(child->localKeys(), (std::vector<std::string>{"x"}));
  child->enableAutoRemapping(true);
  child->set("shared", 3);
  EXPECT_EQ(root->get<int>("shared"), 3);
  EXPECT_EQ(child->get<int>("x"), 1);  // local keys stay local
  EXPECT_EQ(&child->root(), root.get());
  EXPECT_EQ(child->parent(), root.get());
}

TEST(BlackboardTest, AtKeysAddressTheRootScope) {
  auto root = Blackboard::create();
  auto mid = Blackboard::create(root);
  auto leaf = Blackboard::create(mid);
  leaf->set("@flag", true);
  EXPECT_EQ(root->get<bool>("flag"), true);
  EXPECT_EQ(mid->getEntry("flag"), nullptr);
  EXPECT_EQ(leaf->getEntry("@flag"), root->getEntry("flag"));
  EXPECT_EQ(root->getEntry("@flag"), root->getEntry("flag"));
}

// ---- SubTree scopes through XML ----

class BlackboardScopeTest : public ::testing::Test {
 protected:
  Tree build(const std::string& main_body, const std::string& sub_body,
             const std::string& sub_id = "Sub") {
    return h.buildXml(R"(<root BTCPP_format="4" main_tree_to_execute="Main">
  <BehaviorTree ID="Main">)" +
                      main_body + "</BehaviorTree>\n  <BehaviorTree ID=\"" + sub_id + "\">" +
                      sub_body + "</BehaviorTree>\n</root>");
  }
  Harness h;
};

TEST_F(BlackboardScopeTest, SubTreeKeysArePrivateByDefault) {
  auto tree = build(R"(<Sequence><Script code="x := 1"/><SubTree ID="Sub"/></Sequence>)",
                    R"(<Script code="x := 2; y := 5"/>)");
  EXPECT_EQ(tree.tickOnce(), NodeStatus::Success);
  EXPECT_EQ(tree.blackboard().get<int>("x"), 1);
  EXPECT_EQ(tree.blackboard().getEntry("y"), nullptr);
}

TEST_F(BlackboardScopeTest, SubTreeCannotReadParentKeysUnlessRemapped) {
  auto tree = build(R"(<Sequence><Script code="x := 1"/><SubTree ID="Sub"/></Sequence>)",
                    R"(<Script code="seen := x"/>)");
  try {
    tree.tickOnce();
    FAIL() << "expected NodeError";
  } catch (const NodeError& e) {
    EXPECT_NE(std::string(e.what()).find("variable 'x' does not exist"), std::string::npos)
        << e.what();
  }
}

TEST_F(BlackboardScopeTest, ExplicitRemappingConnectsKeys) {
  auto tree = build(R"(<Sequence>
      <Script code="outer_in := 20"/>
      <SubTree ID="Sub" input="{outer_in}" output="{outer_out}"/>
    </Sequence>)",
                    R"(<Script code="output := input + 1; local := 1"/>)");
  EXPECT_EQ(tree.tickOnce(), NodeStatus::Success);
  EXPECT_EQ(tree.blackboard().get<int>("outer_out"), 21);
  EXPECT_EQ(tree.blackboard().getEntry("output"), nullptr);
  EXPECT_EQ(tree.blackboard().getEntry("local"), nullptr);
  EXPECT_EQ(tree.blackboard().localKeys(), (std::vector<std::string>{"outer_in", "outer_out"}));
}

TEST_F(BlackboardScopeTest, AutoremapSharesEveryKeyWithTheParent) {
  auto tree = build(R"(<Sequence>
      <Script code="a := 1"/><SubTree ID="Sub" _autoremap="true"/>
    </Sequence>)",
                    R"(<Script code="b := a + 1"/>)");
  EXPECT_EQ(tree.tickOnce(), NodeStatus::Success);
  EXPECT_EQ(tree.blackboard().get<int>("b"), 2);
}

TEST_F(BlackboardScopeTest, AutoremapFalseKeepsKeysPrivate) {
  auto tree = build(R"(<SubTree ID="Sub" _autoremap="false"/>)", R"(<Script code="b := 1"/>)");
  EXPECT_EQ(tree.tickOnce(), NodeStatus::Success);
  EXPECT_EQ(tree.blackboard().getEntry("b"), nullptr);
}

TEST_F(BlackboardScopeTest, LiteralValuesArePassedToTheSubTree) {
  auto tree = build(R"(<SubTree ID="Sub" wait="100" label="hello"/>)",
                    R"(<Sequence><Script code="copy := label"/><Sleep msec="{wait}"/></Sequence>)");
  EXPECT_EQ(tree.tickOnce(), NodeStatus::Running);
  h.setMs(99);
  EXPECT_EQ(tree.tickOnce(), NodeStatus::Running);
  h.setMs(100);
  EXPECT_EQ(tree.tickOnce(), NodeStatus::Success);
  EXPECT_EQ(tree.blackboard().getEntry("wait"), nullptr);  // the literal lives in the subtree
  EXPECT_EQ(tree.blackboard().getEntry("copy"), nullptr);
}

TEST_F(BlackboardScopeTest, AtKeysReachTheRootFromNestedSubTrees) {
  auto tree = h.buildXml(R"(<root BTCPP_format="4" main_tree_to_execute="Main">
  <BehaviorTree ID="Main"><Sequence><Script code="count := 1"/><SubTree ID="A"/></Sequence></BehaviorTree>
  <BehaviorTree ID="A"><SubTree ID="B"/></BehaviorTree>
  <BehaviorTree ID="B">
    <Sequence>
      <Script code="@count += 1; local := @count"/>
      <SetBlackboard value="{@count}" output_key="@copy"/>
    </Sequence>
  </BehaviorTree>
</root>)");
  EXPECT_EQ(tree.tickOnce(), NodeStatus::Success);
  EXPECT_EQ(tree.blackboard().get<int>("count"), 2);
  EXPECT_EQ(tree.blackboard().get<int>("copy"), 2);
  EXPECT_EQ(tree.blackboard().getEntry("local"), nullptr);
}

TEST_F(BlackboardScopeTest, TheBlackboardPassedInBecomesTheMainScope) {
  auto bb = Blackboard::create();
  bb->set("start", 4);
  auto tree = h.build(R"(<Script code="twice := start * 2"/>)", bb);
  EXPECT_EQ(tree.tickOnce(), NodeStatus::Success);
  EXPECT_EQ(bb->get<int>("twice"), 8);
  EXPECT_EQ(tree.blackboardPtr(), bb);
}

// ---- threads ----

TEST(BlackboardThreadTest, ConcurrentReadsAndWritesOfOneEntryAreConsistent) {
  auto bb = Blackboard::create();
  bb->getOrCreateEntry("text", typeInfo<std::string>());
  constexpr int kWriters = 3, kReaders = 3, kIterations = 4000;
  std::atomic<int> bad_reads{0};
  std::vector<std::thread> threads;
  for (int w = 0; w < kWriters; ++w) {
    threads.emplace_back([&, w] {
      // Each writer writes a string of one repeated character: a torn read would mix them.
      const std::string value(64, static_cast<char>('a' + w));
      for (int i = 0; i < kIterations; ++i) bb->set("text", value);
    });
  }
  for (int r = 0; r < kReaders; ++r) {
    threads.emplace_back([&] {
      for (int i = 0; i < kIterations; ++i) {
        const auto v = bb->get<std::string>("text");
        if (!v) continue;  // not written yet
        if (v->size() != 64 || v->find_first_not_of(v->front()) != std::string::npos) ++bad_reads;
      }
    });
  }
  for (auto& t : threads) t.join();
  EXPECT_EQ(bad_reads.load(), 0);
  EXPECT_EQ(bb->getEntry("text")->sequence(), std::uint64_t{kWriters * kIterations});
}

TEST(BlackboardThreadTest, ConcurrentCreationOfKeysAndScopedLookups) {
  auto root = Blackboard::create();
  auto child = Blackboard::create(root);
  child->enableAutoRemapping(true);
  constexpr int kThreads = 4, kKeys = 300;
  std::atomic<int> mismatches{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&, t] {
      for (int k = 0; k < kKeys; ++k) {
        const std::string key = "k" + std::to_string(k);
        // Every thread creates or finds the same keys, through the child and the root.
        Entry& e = (t % 2 ? *child : *root).getOrCreateEntry(key, typeInfo<int>());
        e.set(k);
        if (root->getEntry(key) != &e) ++mismatches;
        if (child->get<int>("@" + key) != k) ++mismatches;
      }
    });
  }
  for (auto& t : threads) t.join();
  EXPECT_EQ(mismatches.load(), 0);
  EXPECT_EQ(root->localKeys().size(), std::size_t{kKeys});
  EXPECT_TRUE(child->localKeys().empty());
  EXPECT_EQ(root->get<int>("k299"), 299);
}

TEST(BlackboardThreadTest, ATreeTicksWhileAnotherThreadWritesItsBlackboard) {
  // The daemon's pattern: perception writes the newest observation while the tree ticks.
  Harness h;
  auto tree = h.build(R"(<Sequence>
      <ScriptCondition code="spot >= 0"/>
      <SetBlackboard value="{spot}" output_key="seen"/>
    </Sequence>)");
  tree.blackboard().set("spot", 0);
  constexpr int kWrites = 5000, kTicks = 2000;
  std::thread writer([&] {
    for (int i = 1; i <= kWrites; ++i) tree.blackboard().set("spot", i);
  });
  int failures = 0, last = 0, backwards = 0;
  for (int i = 0; i < kTicks; ++i) {
    failures += tree.tickOnce() != NodeStatus::Success;
    const int seen = tree.blackboard().get<int>("seen").value_or(-1);
    backwards += seen < last;  // one writer counting up: a reader never sees it go back
    last = seen;
  }
  writer.join();
  EXPECT_EQ(failures, 0);
  EXPECT_EQ(backwards, 0);
  EXPECT_EQ(tree.blackboard().get<int>("spot"), kWrites);
}

}  // namespace
}  // namespace laserbt::bt
