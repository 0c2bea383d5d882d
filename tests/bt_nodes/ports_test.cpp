// Ports: declarations, defaults, reading and writing through a node, and the text conversions
// of every engine type.

#include "bt_nodes/ports.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <random>
#include <string>

#include "bt_nodes/tree.h"
#include "tests/bt_nodes/bt_test_support.h"

namespace laserbt::bt {
namespace {

using testing::Harness;

// ---- declarations ----

TEST(PortDeclarationTest, InputPortWithoutDefaultIsRequired) {
  const PortInfo p = InputPort<int>("count", "how many");
  EXPECT_EQ(p.name, "count");
  EXPECT_EQ(p.direction, PortDirection::Input);
  EXPECT_EQ(p.type->name, "int");
  EXPECT_EQ(p.description, "how many");
  EXPECT_FALSE(p.default_value.has_value());
  EXPECT_TRUE(p.required());
  EXPECT_FALSE(p.is_script);
}

TEST(PortDeclarationTest, DefaultsAreStoredAsText) {
  EXPECT_EQ(InputPort<int>("n", 5, "").default_value, "5");
  EXPECT_EQ(InputPort<double>("d", 0.25, "").default_value, "0.25");
  EXPECT_EQ(InputPort<bool>("b", false, "").default_value, "false");
  EXPECT_EQ(InputPort<Vector3>("v", Vector3{1, 2, 3}, "").default_value, "1;2;3");
  const PortInfo ref = InputPortText<Pose>("target", "{goal}", "where to go");
  EXPECT_EQ(ref.default_value, "{goal}");
  EXPECT_EQ(ref.type->name, "Pose");
  EXPECT_FALSE(ref.required());
  EXPECT_FALSE(InputPort<int>("n", 5, "").required());
}

TEST(PortDeclarationTest, OutputAndBidirectionalPorts) {
  const PortInfo out = OutputPort<double>("distance", "[m]");
  EXPECT_EQ(out.direction, PortDirection::Output);
  EXPECT_FALSE(out.required());  // an output may be left unbound
  EXPECT_EQ(OutputPort<int>("o", "{result}", "").default_value, "{result}");
  const PortInfo io = BidirectionalPort<std::string>("log");
  EXPECT_EQ(io.direction, PortDirection::InOut);
  EXPECT_TRUE(io.required());
  const PortInfo script = ScriptPort("code", "statements");
  EXPECT_TRUE(script.is_script);
  EXPECT_EQ(script.type->name, "string");
  EXPECT_EQ(toString(PortDirection::Input), "input");
  EXPECT_EQ(toString(PortDirection::Output), "output");
  EXPECT_EQ(toString(PortDirection::InOut), "inout");
}

TEST(PortDeclarationTest, BlackboardKeyRecognisesReferences) {
  EXPECT_EQ(blackboardKey("{goal}"), "goal");
  EXPECT_EQ(blackboardKey("{@goal}"), "@goal");
  EXPECT_EQ(blackboardKey("{a_b1}"), "a_b1");
  EXPECT_EQ(blackboardKey("goal"), std::nullopt);
  EXPECT_EQ(blackboardKey("{}"), std::nullopt);
  EXPECT_EQ(blackboardKey("{ goal}"), std::nullopt);
  EXPECT_EQ(blackboardKey("{goal"), std::nullopt);
  EXPECT_EQ(blackboardKey("x{goal}"), std::nullopt);
  EXPECT_EQ(blackboardKey("{{goal}}"), std::nullopt);
}

// ---- reading and writing through a node ----

class PortNode final : public SyncActionNode {
 public:
  using SyncActionNode::SyncActionNode;
  static PortsList providedPorts() {
    return {InputPort<int>("n", "required int"),
            InputPort<int>("d", 7, "int with a default"),
            InputPortText<int>("shared", "{shared_key}", "int read from a default key"),
            InputPort<Vector3>("v", Vector3{}, "vector"),
            OutputPort<int>("out", "int output"),
            BidirectionalPort<double>("io", "in and out")};
  }

 protected:
  NodeStatus onTick() override { return NodeStatus::Success; }
};

class PortsTest : public ::testing::Test {
 protected:
  PortsTest() { h.registry.registerNode<PortNode>("PortNode"); }
  TreeNode& node(Tree& tree) { return tree.root(); }
  Harness h;
};

TEST_F(PortsTest, LiteralsAndDefaultsAreRead) {
  auto tree = h.build(R"(<PortNode n="3" v="1;2;3" io="{x}"/>)");
  TreeNode& n = node(tree);
  EXPECT_EQ(n.getInput<int>("n").value(), 3);
  EXPECT_EQ(n.getInput<double>("n").value(), 3.0);
  EXPECT_EQ(n.getInput<std::string>("n").value(), "3");
  EXPECT_EQ(n.getInput<int>("d").value(), 7);
  EXPECT_EQ(n.getInput<Vector3>("v").value(), (Vector3{1, 2, 3}));
  EXPECT_EQ(n.port("d")->text, "7");
  EXPECT_EQ(n.port("n")->text, "3");
}

TEST_F(PortsTest, BraceDefaultReadsTheNamedKey) {
  auto tree = h.build(R"(<PortNode n="1" io="{x}"/>)");
  tree.blackboard().set("shared_key", 11);
  EXPECT_EQ(node(tree).getInput<int>("shared").value(), 11);
  EXPECT_EQ(node(tree).port("shared")->text, "{shared_key}");
}

TEST_F(PortsTest, UndeclaredPortIsAnError) {
  auto tree = h.build(R"(<PortNode n="1" io="{x}"/>)");
  const auto r = node(tree).getInput<int>("nope");
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error(), "'PortNode' has no port 'nope'");
  const Status s = node(tree).setOutput("nope", 1);
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error(), "'PortNode' has no port 'nope'");
}

TEST_F(PortsTest, KeyWithoutValueIsAnError) {
  auto tree = h.build(R"(<PortNode n="{count}" io="{x}"/>)");
  const auto r = node(tree).getInput<int>("n");
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error(), "port 'n' ({count}): the entry has no value yet");
}

TEST_F(PortsTest, UnsetPortOfADirectlyBuiltNodeIsAnError) {
  // Without the XML loader nothing checks that required ports are given.
  NodeConfig config;
  config.registration_id = "PortNode";
  config.name = "bare";
  config.path = "bare";
  ManualClock clock;
  auto bb = Blackboard::create();
  config.clock = &clock;
  config.blackboard = bb.get();
  const PortsList ports = PortNode::providedPorts();
  for (const auto& p : ports) config.ports.push_back(PortBinding{&p, "", nullptr, {}});
  PortNode n(std::move(config));
  const auto r = n.getInput<int>("n");
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error(), "port 'n' is not set");
}

TEST_F(PortsTest, NodeWithoutClockOrBlackboardIsRefused) {
  NodeConfig config;
  config.path = "lonely";
  try {
    PortNode n(config);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "node 'lonely' was built without a clock");
  }
  ManualClock clock;
  config.clock = &clock;
  EXPECT_THROW(PortNode n(config), std::invalid_argument);
}

TEST_F(PortsTest, NonConvertibleValueIsAnErrorNamingTheText) {
  auto bb = Blackboard::create();
  bb->set("count", std::string("plenty"));  // an untyped entry holding text
  auto tree = h.build(R"(<PortNode n="{count}" io="{x}"/>)", bb);
  const auto r = node(tree).getInput<int>("n");
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error(), "port 'n' ({count}): 'plenty' is not a valid int");
  const auto lit = node(tree).getInput<Vector3>("d");
  ASSERT_FALSE(lit);
  EXPECT_EQ(lit.error(), "port 'd': cannot convert a value of type int to Vector3");
}

TEST_F(PortsTest, SetOutputWritesTheBoundKey) {
  auto tree = h.build(R"(<PortNode n="1" out="{result}" io="{x}"/>)");
  TreeNode& n = node(tree);
  EXPECT_TRUE(n.setOutput("out", 42));
  EXPECT_EQ(tree.blackboard().get<int>("result"), 42);
  EXPECT_TRUE(n.setOutput("io", 0.5));
  EXPECT_EQ(n.getInput<double>("io").value(), 0.5);
  EXPECT_EQ(tree.blackboard().get<double>("x"), 0.5);
  // The entry has the port's type: text is converted, other types are refused.
  EXPECT_TRUE(n.setOutput("out", std::string("17")));
  EXPECT_EQ(tree.blackboard().get<int>("result"), 17);
  const Status bad = n.setOutput("out", std::string("many"));
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error(), "output port 'out': 'many' is not a valid int");
}

TEST_F(PortsTest, SetOutputToAnUnboundPortIsAnError) {
  auto tree = h.build(R"(<PortNode n="1" io="{x}"/>)");
  const Status s = node(tree).setOutput("out", 1);
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error(), "output port 'out' is not bound to a blackboard key");
  const Status in = node(tree).setOutput("n", 1);
  ASSERT_FALSE(in);
  EXPECT_EQ(in.error(), "port 'n' is an input");
}

TEST_F(PortsTest, ReadingAnOutputPortIsAnError) {
  auto tree = h.build(R"(<PortNode n="1" io="{x}"/>)");
  const auto unbound = node(tree).getInput<int>("out");
  ASSERT_FALSE(unbound);
  EXPECT_EQ(unbound.error(), "port 'out' is an output");
  auto bound = h.build(R"(<PortNode n="1" out="{o}" io="{x}"/>)");
  bound.blackboard().set("o", 5);
  const auto r = node(bound).getInput<int>("out");
  EXPECT_FALSE(r) << "read " << r.value_or(-1) << " from an output port";
}

// ---- Convert<> ----

template <class T>
T roundTrip(const T& v) {
  return Convert<T>::fromString(Convert<T>::toString(v));
}

std::string parseError(std::string_view text, auto parse) {
  try {
    parse(text);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "accepted";
}

TEST(ConvertTest, BoolTexts) {
  for (const char* t : {"true", "True", "TRUE", "1", " true "})
    EXPECT_TRUE(Convert<bool>::fromString(t)) << t;
  for (const char* t : {"false", "False", "FALSE", "0"})
    EXPECT_FALSE(Convert<bool>::fromString(t)) << t;
  EXPECT_EQ(roundTrip(true), true);
  EXPECT_EQ(roundTrip(false), false);
  EXPECT_EQ(parseError("yes", Convert<bool>::fromString),
            "'yes' is not a valid bool (true or false)");
  EXPECT_EQ(parseError("", Convert<bool>::fromString), "'' is not a valid bool (true or false)");
}

TEST(ConvertTest, IntegerTexts) {
  EXPECT_EQ(Convert<int>::fromString("42"), 42);
  EXPECT_EQ(Convert<int>::fromString("+5"), 5);
  EXPECT_EQ(Convert<int>::fromString(" -8 "), -8);
  EXPECT_EQ(Convert<int>::fromString("2147483647"), 2147483647);
  EXPECT_EQ(Convert<std::int64_t>::fromString("9000000000"), 9000000000LL);
  for (int v : {0, 1, -1, 2147483647, -2147483647 - 1}) EXPECT_EQ(roundTrip(v), v);
  EXPECT_EQ(roundTrip(std::int64_t{-9000000000LL}), -9000000000LL);
  EXPECT_EQ(parseError("2147483648", Convert<int>::fromString), "'2147483648' is not a valid int");
  for (const char* bad : {"12abc", "1.5", "0x10", "", "+", "- 1", "1 2"}) {
    EXPECT_EQ(parseError(bad, Convert<int>::fromString),
              "'" + std::string(bad) + "' is not a valid int");
  }
  EXPECT_EQ(parseError("1e3", Convert<std::int64_t>::fromString), "'1e3' is not a valid int64");
}

TEST(ConvertTest, DoubleTextsRoundTripExactly) {
  EXPECT_EQ(Convert<double>::fromString("0.1"), 0.1);
  EXPECT_EQ(Convert<double>::fromString("-2.5e-3"), -2.5e-3);
  EXPECT_EQ(Convert<double>::fromString("+3"), 3.0);
  EXPECT_EQ(Convert<double>::toString(0.5), "0.5");
  EXPECT_EQ(Convert<double>::toString(3.0), "3");
  std::mt19937_64 rng(20240601);
  std::uniform_real_distribution<double> dist(-1e6, 1e6);
  for (int i = 0; i < 1000; ++i) {
    const double v = dist(rng);
    EXPECT_EQ(roundTrip(v), v) << Convert<double>::toString(v);
  }
  for (const char* bad : {"nan", "inf", "-inf", "1e400", "abc", "", "1.2.3", "1,5"}) {
    EXPECT_EQ(parseError(bad, Convert<double>::fromString),
              "'" + std::string(bad) + "' is not a valid double");
  }
}

TEST(ConvertTest, StringIsKeptAsIs) {
  EXPECT_EQ(Convert<std::string>::fromString("  a;b  "), "  a;b  ");
  EXPECT_EQ(roundTrip(std::string("x,y")), "x,y");
}

TEST(ConvertTest, Vector3Texts) {
  EXPECT_EQ(Convert<Vector3>::fromString("1;2;3"), (Vector3{1, 2, 3}));
  EXPECT_EQ(Convert<Vector3>::fromString("0.5, -1, 2e-1"), (Vector3{0.5, -1, 0.2}));
  EXPECT_EQ(Convert<Vector3>::toString({0.25, -1, 0}), "0.25;-1;0");
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> dist(-10, 10);
  for (int i = 0; i < 100; ++i) {
    const Vector3 v{dist(rng), dist(rng), dist(rng)};
    EXPECT_EQ(roundTrip(v), v);
  }
  for (const char* bad : {"1;2", "1;2;3;4", "a;b;c", "", "1;;3", "1;2;3;"}) {
    EXPECT_EQ(parseError(bad, Convert<Vector3>::fromString),
              "'" + std::string(bad) + "' is not a valid Vector3 (x;y;z)");
  }
}

// Rotates v by the unit quaternion of p.
Vector3 rotate(const Pose& p, const Vector3& v) {
  const double w = p.qw, x = p.qx, y = p.qy, z = p.qz;
  const double r[3][3] = {{1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)},
                          {2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)},
                          {2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)}};
  return {r[0][0] * v.x + r[0][1] * v.y + r[0][2] * v.z,
          r[1][0] * v.x + r[1][1] * v.y + r[1][2] * v.z,
          r[2][0] * v.x + r[2][1] * v.y + r[2][2] * v.z};
}

// Rz(yaw) * Ry(pitch) * Rx(roll) applied to v: fixed-axis X, then Y, then Z.
Vector3 rotateRpy(double roll, double pitch, double yaw, Vector3 v) {
  v = {v.x, std::cos(roll) * v.y - std::sin(roll) * v.z,
       std::sin(roll) * v.y + std::cos(roll) * v.z};
  v = {std::cos(pitch) * v.x + std::sin(pitch) * v.z, v.y,
       -std::sin(pitch) * v.x + std::cos(pitch) * v.z};
  return {std::cos(yaw) * v.x - std::sin(yaw) * v.y, std::sin(yaw) * v.x + std::cos(yaw) * v.y,
          v.z};
}

TEST(ConvertTest, PoseFromThreeNumbersHasIdentityRotation) {
  EXPECT_EQ(Convert<Pose>::fromString("0.4;-0.1;0.2"), (Pose{{0.4, -0.1, 0.2}, 1, 0, 0, 0}));
}

TEST(ConvertTest, PoseFromSixNumbersIsRollPitchYaw) {
  const Pose yaw = Convert<Pose>::fromString("1;2;3;0;0;1.5707963267948966");
  EXPECT_EQ(yaw.position, (Vector3{1, 2, 3}));
  EXPECT_NEAR(yaw.qw, std::sqrt(0.5), 1e-12);
  EXPECT_NEAR(yaw.qz, std::sqrt(0.5), 1e-12);
  EXPECT_NEAR(yaw.qx, 0.0, 1e-12);
  EXPECT_NEAR(yaw.qy, 0.0, 1e-12);
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> angle(-3.1, 3.1);
  for (int i = 0; i < 50; ++i) {
    const double r = angle(rng), p = angle(rng) / 2, y = angle(rng);
    const Pose pose = Convert<Pose>::fromString("0;0;0;" + Convert<double>::toString(r) + ";" +
                                                Convert<double>::toString(p) + ";" +
                                                Convert<double>::toString(y));
    EXPECT_NEAR(pose.qw * pose.qw + pose.qx * pose.qx + pose.qy * pose.qy + pose.qz * pose.qz, 1.0,
                1e-12);
    for (const Vector3 v : {Vector3{1, 0, 0}, Vector3{0, 1, 0}, Vector3{0.3, -0.2, 0.9}}) {
      const Vector3 got = rotate(pose, v), want = rotateRpy(r, p, y, v);
      EXPECT_NEAR(got.x, want.x, 1e-9);
      EXPECT_NEAR(got.y, want.y, 1e-9);
      EXPECT_NEAR(got.z, want.z, 1e-9);
    }
  }
}

TEST(ConvertTest, PoseFromSevenNumbersIsNormalised) {
  const Pose p = Convert<Pose>::fromString("1;2;3;2;0;0;0");
  EXPECT_EQ(p, (Pose{{1, 2, 3}, 1, 0, 0, 0}));
  const Pose q = Convert<Pose>::fromString("0;0;0;1;1;1;1");
  EXPECT_DOUBLE_EQ(q.qw, 0.5);
  EXPECT_DOUBLE_EQ(q.qz, 0.5);
  // toString writes 7 numbers, which read back to the same pose.
  const Pose back = roundTrip(Pose{{0.1, -0.2, 0.3}, 0.5, 0.5, 0.5, 0.5});
  EXPECT_EQ(back.position, (Vector3{0.1, -0.2, 0.3}));
  EXPECT_DOUBLE_EQ(back.qw, 0.5);
  EXPECT_DOUBLE_EQ(back.qx, 0.5);
  EXPECT_EQ(Convert<Pose>::toString(Pose{{1, 2, 3}, 1, 0, 0, 0}), "1;2;3;1;0;0;0");
}

TEST(ConvertTest, MalformedPoseTextsAreRefused) {
  const std::string kind = "Pose (x;y;z, x;y;z;roll;pitch;yaw or x;y;z;qw;qx;qy;qz)";
  for (const char* bad : {"1", "1;2", "1;2;3;4", "1;2;3;4;5", "1;2;3;4;5;6;7;8", "x;y;z", ""}) {
    EXPECT_EQ(parseError(bad, Convert<Pose>::fromString),
              "'" + std::string(bad) + "' is not a valid " + kind);
  }
  EXPECT_EQ(parseError("1;2;3;0;0;0;0", Convert<Pose>::fromString),
            "'1;2;3;0;0;0;0' is not a valid Pose (the quaternion has zero length)");
}

}  // namespace
}  // namespace laserbt::bt
