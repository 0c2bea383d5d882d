// Validation of tree files: every error with its line, all errors of a file at once, and hostile
// input that must neither crash nor hang.

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "bt_nodes/xml_loader.h"
#include "tests/bt_nodes/bt_test_support.h"

namespace laserbt::bt {
namespace {

using Severity = Diagnostic::Severity;

class ValidationTest : public ::testing::Test {
 protected:
  ValidationTest() {
    registerBuiltinNodes(registry);
    registry.registerSimpleAction("ProduceVector", [](TreeNode&) { return NodeStatus::Success; },
                                  {OutputPort<Vector3>("out", "a vector")});
    registry.registerSimpleAction("ProduceInt", [](TreeNode&) { return NodeStatus::Success; },
                                  {OutputPort<int>("out", "an int")});
  }
  ValidationReport validate(std::string_view xml, LoadOptions options = {}) {
    return XmlLoader(registry, std::move(options)).validateText(xml, "tree.xml");
  }
  static std::vector<Diagnostic> errors(const ValidationReport& r) {
    std::vector<Diagnostic> out;
    for (const auto& d : r.diagnostics) {
      if (d.severity == Severity::Error) out.push_back(d);
    }
    return out;
  }
  // The only error of the report: its line and that its message contains `text`.
  static void expectOneError(const ValidationReport& r, int line, const std::string& text) {
    const auto e = errors(r);
    ASSERT_EQ(e.size(), 1u) << r.toString();
    EXPECT_EQ(e[0].line, line) << r.toString();
    EXPECT_NE(e[0].message.find(text), std::string::npos) << "message: " << e[0].message;
    EXPECT_EQ(e[0].file, "tree.xml");
  }
  NodeRegistry registry;
};

TEST_F(ValidationTest, AValidFileHasNoDiagnostics) {
  const auto r = validate(R"(<root BTCPP_format="4">
  <BehaviorTree ID="Main">
    <Sequence><Sleep msec="5"/><AlwaysSuccess/></Sequence>
  </BehaviorTree>
</root>)");
  EXPECT_TRUE(r.ok());
  EXPECT_TRUE(r.diagnostics.empty()) << r.toString();
  EXPECT_EQ(r.main_tree, "Main");
}

TEST_F(ValidationTest, MalformedXmlIsReportedAtItsLine) {
  const auto r = validate(R"(<root BTCPP_format="4">
  <BehaviorTree ID="Main">
    <Sequence>
      <AlwaysSuccess/>
  </BehaviorTree>
</root>)");
  ASSERT_FALSE(r.ok());
  const auto e = errors(r);
  ASSERT_EQ(e.size(), 1u) << r.toString();
  EXPECT_NE(e[0].message.find("malformed XML"), std::string::npos) << e[0].message;
  // tinyxml2 names the element that is not closed, at the line where it was opened.
  EXPECT_NE(e[0].message.find("Sequence"), std::string::npos) << e[0].message;
  EXPECT_EQ(e[0].line, 3) << r.toString();
  const auto unclosed =
      validate("<root BTCPP_format=\"4\">\n<BehaviorTree ID=\"Main\">\n<Sleep msec=\"5/>\n");
  ASSERT_FALSE(unclosed.ok());
  EXPECT_NE(unclosed.toString().find("malformed XML"), std::string::npos) << unclosed.toString();
}

TEST_F(ValidationTest, DiagnosticToStringIsCompilerStyle) {
  const auto r = validate(
      "<root BTCPP_format=\"4\">\n<BehaviorTree ID=\"Main\">\n<Sleep/>\n</BehaviorTree>\n</root>");
  ASSERT_EQ(r.diagnostics.size(), 1u);
  EXPECT_EQ(r.diagnostics[0].toString(),
            "tree.xml:3: error: 'Sleep' needs port 'msec' (int): how long to wait [ms]");
  EXPECT_EQ(r.toString(), r.diagnostics[0].toString() + "\n");
}

TEST_F(ValidationTest, WrongFormatIsAnErrorAndAMissingOneAWarning) {
  expectOneError(validate(R"(<root BTCPP_format="3">
  <BehaviorTree ID="Main"><AlwaysSuccess/></BehaviorTree>
</root>)"),
                 1, "BTCPP_format=\"3\" is not supported");
  const auto missing = validate(R"(
<root>
  <BehaviorTree ID="Main"><AlwaysSuccess/></BehaviorTree>
</root>)");
  EXPECT_TRUE(missing.ok()) << missing.toString();
  ASSERT_EQ(missing.diagnostics.size(), 1u);
  EXPECT_EQ(missing.diagnostics[0].severity, Severity::Warning);
  EXPECT_EQ(missing.diagnostics[0].line, 2);
  EXPECT_NE(missing.diagnostics[0].message.find("missing BTCPP_format"), std::string::npos);
  EXPECT_NE(missing.diagnostics[0].toString().find("tree.xml:2: warning: "), std::string::npos);
}

TEST_F(ValidationTest, WrongTopElementIsAnError) {
  expectOneError(validate("\n<tree/>"), 2, "the top element must be <root>, not <tree>");
}

TEST_F(ValidationTest, UnknownMainTreeIsAnError) {
  expectOneError(validate(R"(<root BTCPP_format="4"
      main_tree_to_execute="Nope">
  <BehaviorTree ID="A"><AlwaysSuccess/></BehaviorTree>
  <BehaviorTree ID="B"><AlwaysSuccess/></BehaviorTree>
</root>)"),
                 1, "main tree 'Nope' does not exist; trees: A, B");
  LoadOptions options;
  options.main_tree = "C";
  const auto r = validate(R"(<root BTCPP_format="4" main_tree_to_execute="A">
  <BehaviorTree ID="A"><AlwaysSuccess/></BehaviorTree>
</root>)",
                          options);
  ASSERT_EQ(errors(r).size(), 1u) << r.toString();
  EXPECT_NE(errors(r)[0].message.find("main tree 'C' does not exist"), std::string::npos);
}

TEST_F(ValidationTest, SeveralTreesWithoutMainTreeIsAmbiguous) {
  expectOneError(validate(R"(<root BTCPP_format="4">
  <BehaviorTree ID="A"><AlwaysSuccess/></BehaviorTree>
  <BehaviorTree ID="B"><AlwaysSuccess/></BehaviorTree>
</root>)"),
                 1, "several trees (A, B) and no main_tree_to_execute");
}

TEST_F(ValidationTest, AFileWithoutTreesIsAnError) {
  expectOneError(validate(R"(<root BTCPP_format="4"></root>)"), 1, "no <BehaviorTree> found");
}

TEST_F(ValidationTest, DuplicateTreeIdsAreErrors) {
  expectOneError(validate(R"(<root BTCPP_format="4" main_tree_to_execute="A">
  <BehaviorTree ID="A"><AlwaysSuccess/></BehaviorTree>
  <BehaviorTree ID="B"><AlwaysSuccess/></BehaviorTree>
  <BehaviorTree ID="A"><AlwaysFailure/></BehaviorTree>
</root>)"),
                 4, "duplicate BehaviorTree ID 'A' (first defined at tree.xml:2)");
}

TEST_F(ValidationTest, TreeStructureErrors) {
  const auto r = validate(R"(<root BTCPP_format="4" main_tree_to_execute="A">
  <BehaviorTree ID="A"><AlwaysSuccess/><AlwaysFailure/></BehaviorTree>
  <BehaviorTree><AlwaysSuccess/></BehaviorTree>
  <BehaviorTree ID="Empty"></BehaviorTree>
  <Stray/>
</root>)");
  const auto e = errors(r);
  ASSERT_EQ(e.size(), 4u) << r.toString();
  EXPECT_EQ(e[0].line, 2);
  EXPECT_NE(e[0].message.find("BehaviorTree 'A' must have exactly one root node, it has 2"),
            std::string::npos);
  EXPECT_EQ(e[1].line, 3);
  EXPECT_NE(e[1].message.find("<BehaviorTree> needs an ID attribute"), std::string::npos);
  EXPECT_EQ(e[2].line, 4);
  EXPECT_NE(e[2].message.find("it has 0"), std::string::npos);
  EXPECT_EQ(e[3].line, 5);
  EXPECT_NE(e[3].message.find("unexpected element <Stray>"), std::string::npos);
}

TEST_F(ValidationTest, UnknownNodeSuggestsTheClosestId) {
  expectOneError(validate(R"(<root BTCPP_format="4">
  <BehaviorTree ID="Main">
    <Sequnce>
      <AlwaysSuccess/>
    </Sequnce>
  </BehaviorTree>
</root>)"),
                 3, "unknown node 'Sequnce'; did you mean 'Sequence'?");
  const auto far = validate(R"(<root BTCPP_format="4">
  <BehaviorTree ID="Main"><LaunchRocket/></BehaviorTree>
</root>)");
  ASSERT_EQ(errors(far).size(), 1u);
  EXPECT_EQ(errors(far)[0].message, "unknown node 'LaunchRocket'");
}

TEST_F(ValidationTest, UnknownPortSuggestsTheClosestPort) {
  expectOneError(validate(R"(<root BTCPP_format="4">
  <BehaviorTree ID="Main">
    <Sleep msecs="10" msec="10"/>
  </BehaviorTree>
</root>)"),
                 3, "'Sleep' has no port 'msecs'; did you mean 'msec'?");
  const auto none = validate(R"(<root BTCPP_format="4">
  <BehaviorTree ID="Main"><AlwaysSuccess speed="3"/></BehaviorTree>
</root>)");
  ASSERT_EQ(errors(none).size(), 1u);
  EXPECT_EQ(errors(none)[0].message, "'AlwaysSuccess' has no port 'speed' (it has no ports)");
}

TEST_F(ValidationTest, MissingRequiredPort) {
  expectOneError(validate(R"(<root BTCPP_format="4">
  <BehaviorTree ID="Main">
    <Sequence>
      <Timeout>
        <AlwaysSuccess/>
      </Timeout>
    </Sequence>
  </BehaviorTree>
</root>)"),
                 4, "'Timeout' needs port 'msec' (int)");
}

TEST_F(ValidationTest, LiteralThatDoesNotConvertToThePortType) {
  expectOneError(validate(R"(<root BTCPP_format="4">
  <BehaviorTree ID="Main">
    <Sequence>
      <Sleep msec="ten"/>
    </Sequence>
  </BehaviorTree>
</root>)"),
                 4, "port 'msec' of 'Sleep': 'ten' is not a valid int");
  expectOneError(validate(R"(<root BTCPP_format="4">
  <BehaviorTree ID="Main">
    <RunOnce then_skip="maybe"><AlwaysSuccess/></RunOnce>
  </BehaviorTree>
</root>)"),
                 3, "'maybe' is not a valid bool");
  expectOneError(validate(R"(<root BTCPP_format="4">
  <BehaviorTree ID="Main">
    <Sleep msec="{ spaced }"/>
  </BehaviorTree>
</root>)"),
                 3, "is not a valid blackboard reference");
  expectOneError(validate(R"(<root BTCPP_format="4">
  <BehaviorTree ID="Main">
    <ProduceInt out="literal"/>
  </BehaviorTree>
</root>)"),
                 3, "output port 'out' of 'ProduceInt' must name a blackboard key");
}

TEST_F(ValidationTest, KeyTypeDisagreementInOneTree) {
  expectOneError(validate(R"(<root BTCPP_format="4">
  <BehaviorTree ID="Main">
    <Sequence>
      <ProduceVector out="{t}"/>
      <Sleep msec="{t}"/>
    </Sequence>
  </BehaviorTree>
</root>)"),
                 5,
                 "blackboard key 't' is used as int by Sleep.msec but as Vector3 by "
                 "ProduceVector.out at tree.xml:4");
}

TEST_F(ValidationTest, KeysOfTheSameTypeAndTextReadersAgree) {
  const auto r = validate(R"(<root BTCPP_format="4">
  <BehaviorTree ID="Main">
    <Sequence>
      <ProduceInt out="{t}"/>
      <Sleep msec="{t}"/>
      <Switch2 variable="{t}" case_1="1" case_2="2">
        <AlwaysSuccess/><AlwaysSuccess/><AlwaysSuccess/>
      </Switch2>
      <SetBlackboard value="{t}" output_key="copy"/>
    </Sequence>
  </BehaviorTree>
</root>)");
  EXPECT_TRUE(r.diagnostics.empty()) << r.toString();
}

TEST_F(ValidationTest, KeyTypeDisagreementAcrossSubTreeRemapping) {
  expectOneError(validate(R"(<root BTCPP_format="4" main_tree_to_execute="Main">
  <BehaviorTree ID="Main">
    <Sequence>
      <ProduceVector out="{v}"/>
      <SubTree ID="Waiter" duration="{v}"/>
    </Sequence>
  </BehaviorTree>
  <BehaviorTree ID="Waiter">
    <Sleep msec="{duration}"/>
  </BehaviorTree>
</root>)"),
                 9, "blackboard key 'duration' is used as int by Sleep.msec but as Vector3");
  // Without the remapping the keys are different and nothing disagrees.
  const auto private_keys = validate(R"(<root BTCPP_format="4" main_tree_to_execute="Main">
  <BehaviorTree ID="Main">
    <Sequence><ProduceVector out="{duration}"/><SubTree ID="Waiter"/></Sequence>
  </BehaviorTree>
  <BehaviorTree ID="Waiter"><Sleep msec="{duration}"/></BehaviorTree>
</root>)");
  EXPECT_TRUE(private_keys.ok()) << private_keys.toString();
}

TEST_F(ValidationTest, KeyTypeDisagreementAcrossAutoremap) {
  const auto r = validate(R"(<root BTCPP_format="4" main_tree_to_execute="Main">
  <BehaviorTree ID="Main">
    <Sequence>
      <ProduceVector out="{v}"/>
      <SubTree ID="Waiter" _autoremap="true"/>
    </Sequence>
  </BehaviorTree>
  <BehaviorTree ID="Waiter">
    <Sleep msec="{v}"/>
  </BehaviorTree>
</root>)");
  const auto e = errors(r);
  ASSERT_EQ(e.size(), 1u) << r.toString();
  EXPECT_EQ(e[0].line, 9);
  EXPECT_NE(e[0].message.find("blackboard key 'v' is used as int by Sleep.msec but as Vector3"),
            std::string::npos)
      << e[0].message;
}

TEST_F(ValidationTest, KeyTypeDisagreementThroughRootKeys) {
  const auto r = validate(R"(<root BTCPP_format="4" main_tree_to_execute="Main">
  <BehaviorTree ID="Main">
    <Sequence><ProduceVector out="{goal}"/><SubTree ID="Sub"/></Sequence>
  </BehaviorTree>
  <BehaviorTree ID="Sub">
    <Sleep msec="{@goal}"/>
  </BehaviorTree>
</root>)");
  const auto e = errors(r);
  ASSERT_EQ(e.size(), 1u) << r.toString();
  EXPECT_NE(e[0].message.find("blackboard key 'goal'"), std::string::npos) << e[0].message;
}

TEST_F(ValidationTest, WrongChildCounts) {
  const auto r = validate(R"(<root BTCPP_format="4">
  <BehaviorTree ID="Main">
    <Sequence>
      <Inverter>
        <AlwaysSuccess/>
        <AlwaysFailure/>
      </Inverter>
      <Fallback/>
      <AlwaysSuccess>
        <AlwaysFailure/>
      </AlwaysSuccess>
      <IfThenElse>
        <AlwaysSuccess/><AlwaysSuccess/><AlwaysSuccess/><AlwaysSuccess/>
      </IfThenElse>
      <Switch2 variable="x" case_1="a" case_2="b"><AlwaysSuccess/></Switch2>
    </Sequence>
  </BehaviorTree>
</root>)");
  const auto e = errors(r);
  ASSERT_EQ(e.size(), 5u) << r.toString();
  EXPECT_EQ(e[0].line, 4);
  EXPECT_EQ(e[0].message, "Decorator 'Inverter' takes exactly 1 child, it has 2");
  EXPECT_EQ(e[1].line, 8);
  EXPECT_EQ(e[1].message, "Control 'Fallback' takes at least 1 child, it has 0");
  EXPECT_EQ(e[2].line, 9);
  EXPECT_EQ(e[2].message, "Action 'AlwaysSuccess' takes no children, it has 1");
  EXPECT_EQ(e[3].line, 12);
  EXPECT_EQ(e[3].message, "Control 'IfThenElse' takes 2 to 3 children, it has 4");
  EXPECT_EQ(e[4].line, 15);
  EXPECT_EQ(e[4].message, "Control 'Switch2' takes exactly 3 children, it has 1");
}

TEST_F(ValidationTest, SubTreeErrors) {
  const auto r = validate(R"(<root BTCPP_format="4" main_tree_to_execute="Main">
  <BehaviorTree ID="Main">
    <Sequence>
      <SubTree ID="Helpr"/>
      <SubTree ID="Helper"><AlwaysSuccess/></SubTree>
      <SubTree ID="Helper" _autoremap="sometimes"/>
      <SubTree ID="Helper" _remap="x"/>
      <SubTree/>
    </Sequence>
  </BehaviorTree>
  <BehaviorTree ID="Helper"><AlwaysSuccess/></BehaviorTree>
</root>)");
  const auto e = errors(r);
  ASSERT_EQ(e.size(), 5u) << r.toString();
  EXPECT_EQ(e[0].line, 4);
  EXPECT_EQ(e[0].message, "SubTree 'Helpr' does not exist; did you mean 'Helper'?");
  EXPECT_EQ(e[1].line, 5);
  EXPECT_NE(e[1].message.find("must not have children"), std::string::npos);
  EXPECT_EQ(e[2].line, 6);
  EXPECT_NE(e[2].message.find("_autoremap: 'sometimes' is not a valid bool"), std::string::npos);
  EXPECT_EQ(e[3].line, 7);
  EXPECT_EQ(e[3].message, "unknown attribute '_remap' on SubTree");
  EXPECT_EQ(e[4].line, 8);
  EXPECT_NE(e[4].message.find("needs an ID attribute"), std::string::npos);
}

TEST_F(ValidationTest, TreeThatContainsItselfThroughSubTrees) {
  const auto r = validate(R"(<root BTCPP_format="4" main_tree_to_execute="A">
  <BehaviorTree ID="A">
    <Sequence><SubTree ID="B"/></Sequence>
  </BehaviorTree>
  <BehaviorTree ID="B">
    <SubTree ID="C"/>
  </BehaviorTree>
  <BehaviorTree ID="C">
    <Fallback><AlwaysFailure/><SubTree ID="A"/></Fallback>
  </BehaviorTree>
  <BehaviorTree ID="Self">
    <SubTree ID="Self"/>
  </BehaviorTree>
</root>)");
  const auto e = errors(r);
  ASSERT_FALSE(e.empty()) << r.toString();
  bool cycle = false, self = false;
  for (const auto& d : e) {
    cycle |= d.message.find("tree 'A' contains itself through SubTree: A -> B -> C -> A") !=
                 std::string::npos &&
             d.line == 9;
    self |= d.message.find("tree 'Self' contains itself through SubTree: Self -> Self") !=
                std::string::npos &&
            d.line == 12;
  }
  EXPECT_TRUE(cycle) << r.toString();
  EXPECT_TRUE(self) << r.toString();
}

TEST_F(ValidationTest, ScriptSyntaxErrorsNameTheColumn) {
  const auto r = validate(R"(<root BTCPP_format="4">
  <BehaviorTree ID="Main">
    <Sequence>
      <Script code="x := := 1"/>
      <AlwaysSuccess _skipIf="a &amp;&amp;"/>
      <ScriptCondition code="(1 + 2"/>
      <Precondition if="1 +* 2"><AlwaysSuccess/></Precondition>
    </Sequence>
  </BehaviorTree>
</root>)");
  const auto e = errors(r);
  ASSERT_EQ(e.size(), 4u) << r.toString();
  EXPECT_EQ(e[0].line, 4);
  EXPECT_NE(e[0].message.find("script in port 'code', column 6:"), std::string::npos)
      << e[0].message;
  EXPECT_EQ(e[1].line, 5);
  EXPECT_NE(e[1].message.find("script in _skipIf, column"), std::string::npos) << e[1].message;
  EXPECT_EQ(e[2].line, 6);
  EXPECT_NE(e[2].message.find("script in port 'code', column 7:"), std::string::npos)
      << e[2].message;
  EXPECT_EQ(e[3].line, 7);
  EXPECT_NE(e[3].message.find("script in port 'if', column 4:"), std::string::npos) << e[3].message;
}

TEST_F(ValidationTest, AllErrorsOfAFileAreReportedInLineOrder) {
  const auto r = validate(R"(<root BTCPP_format="4" main_tree_to_execute="Main">
  <BehaviorTree ID="Main">
    <Sequence>
      <Sleep/>
      <Sleep msec="x"/>
      <Fallbak><AlwaysSuccess/></Fallbak>
      <SubTree ID="Missing"/>
      <Inverter/>
    </Sequence>
  </BehaviorTree>
  <BehaviorTree ID="Other">
    <Script code="1 +"/>
  </BehaviorTree>
  <BehaviorTree ID="Other"><AlwaysSuccess/></BehaviorTree>
</root>)");
  const auto e = errors(r);
  std::vector<int> lines;
  for (const auto& d : e) lines.push_back(d.line);
  EXPECT_EQ(lines, (std::vector<int>{4, 5, 6, 7, 8, 12, 14})) << r.toString();
}

// ---- hostile input ----

TEST_F(ValidationTest, EmptyInputIsAnError) {
  for (const char* text : {"", "   \n\n  ", "<!-- only a comment -->"}) {
    const auto r = validate(text);
    EXPECT_FALSE(r.ok()) << "'" << text << "'";
    EXPECT_FALSE(errors(r).empty());
  }
}

TEST_F(ValidationTest, BinaryGarbageIsAnError) {
  std::mt19937 rng(1234);
  std::uniform_int_distribution<int> byte(0, 255);
  for (int round = 0; round < 20; ++round) {
    std::string garbage(4096, '\0');
    for (char& c : garbage) c = static_cast<char>(byte(rng));
    if (round % 2) garbage = "<root BTCPP_format=\"4\">" + garbage;  // starts well, then breaks
    const auto r = validate(garbage);
    EXPECT_FALSE(r.ok()) << "round " << round;
  }
}

TEST_F(ValidationTest, FiftyMegabyteFileIsHandledQuickly) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("laserbt_validation_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto file = dir / "big.xml";
  int lines = 0;
  {
    std::ofstream out(file, std::ios::binary);
    out << "<root BTCPP_format=\"4\">\n<BehaviorTree ID=\"Big\">\n<Sequence>\n";
    lines = 3;
    const std::string line =
        "<AlwaysSuccess name=\"a fairly long node name to fill the file quickly\"/>\n";
    std::size_t bytes = 0;
    while (bytes < 50u * 1024u * 1024u) {
      out << line;
      bytes += line.size();
      ++lines;
    }
    out << "<NoSuchNode/>\n</Sequence>\n</BehaviorTree>\n</root>\n";
  }
  // The test measures itself (not logic code): processor time, which other jobs sharing the
  // machine do not inflate, and wall time only as a guard against hangs.
  const std::clock_t cpu_start = std::clock();
  const auto wall_start = std::chrono::steady_clock::now();
  const auto r = XmlLoader(registry).validateFile(file);
  const double cpu_seconds = static_cast<double>(std::clock() - cpu_start) / CLOCKS_PER_SEC;
  const double wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  std::filesystem::remove_all(dir);
  const auto e = errors(r);
  ASSERT_EQ(e.size(), 1u) << r.toString().substr(0, 1000);
  EXPECT_EQ(e[0].line, lines + 1);
  EXPECT_NE(e[0].message.find("unknown node 'NoSuchNode'"), std::string::npos);
#if !defined(__SANITIZE_ADDRESS__)
  // The processor-time bound holds for the optimised build (about 2.7 s here). Under
  // AddressSanitizer the same work takes twice as long and nears the bound (5.1 s once, on a
  // loaded machine), so there only the hang guard below applies: the sanitizer suite looks for
  // memory errors, and speed is measured on the plain build.
  EXPECT_LT(cpu_seconds, 5.0);
#endif
  EXPECT_LT(wall_seconds, 60.0);
  RecordProperty("validate_cpu_seconds", std::to_string(cpu_seconds));
  std::printf("validated a %d-line 50 MB file in %.2f s processor time (%.2f s wall)\n", lines,
              cpu_seconds, wall_seconds);
}

TEST_F(ValidationTest, FilesOverTheSizeLimitAreRefused) {
  LoadOptions options;
  options.max_file_bytes = 1000;
  const std::string big = "<root BTCPP_format=\"4\">" + std::string(2000, ' ') + "</root>";
  const auto r = validate(big, options);
  ASSERT_EQ(errors(r).size(), 1u) << r.toString();
  EXPECT_NE(errors(r)[0].message.find("larger than the limit of 1000"), std::string::npos);
}

TEST_F(ValidationTest, DeepNestingIsAnErrorNotACrash) {
  constexpr int kDepth = 10000;
  std::string xml = "<root BTCPP_format=\"4\"><BehaviorTree ID=\"Deep\">";
  for (int i = 0; i < kDepth; ++i) xml += "<Inverter>";
  xml += "<AlwaysSuccess/>";
  for (int i = 0; i < kDepth; ++i) xml += "</Inverter>";
  xml += "</BehaviorTree></root>";
  const auto r = validate(xml);
  EXPECT_FALSE(r.ok());
  ASSERT_FALSE(errors(r).empty());
  EXPECT_NE(errors(r)[0].message.find("malformed XML"), std::string::npos) << errors(r)[0].message;
}

TEST_F(ValidationTest, BillionLaughsIsNotExpanded) {
  const auto r = validate(R"(<?xml version="1.0"?>
<!DOCTYPE lolz [
  <!ENTITY lol "lol">
  <!ENTITY lol2 "&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;">
  <!ENTITY lol3 "&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;">
  <!ENTITY lol4 "&lol3;&lol3;&lol3;&lol3;&lol3;&lol3;&lol3;&lol3;&lol3;&lol3;">
  <!ENTITY lol5 "&lol4;&lol4;&lol4;&lol4;&lol4;&lol4;&lol4;&lol4;&lol4;&lol4;">
  <!ENTITY lol6 "&lol5;&lol5;&lol5;&lol5;&lol5;&lol5;&lol5;&lol5;&lol5;&lol5;">
  <!ENTITY lol7 "&lol6;&lol6;&lol6;&lol6;&lol6;&lol6;&lol6;&lol6;&lol6;&lol6;">
  <!ENTITY lol8 "&lol7;&lol7;&lol7;&lol7;&lol7;&lol7;&lol7;&lol7;&lol7;&lol7;">
  <!ENTITY lol9 "&lol8;&lol8;&lol8;&lol8;&lol8;&lol8;&lol8;&lol8;&lol8;&lol8;">
]>
<root BTCPP_format="4">
  <BehaviorTree ID="Main">
    <Sleep msec="&lol9;"/>
  </BehaviorTree>
</root>)");
  const auto e = errors(r);
  ASSERT_FALSE(e.empty()) << r.toString();
  EXPECT_LT(r.toString().size(), 2000u);  // nothing was expanded into the messages
  EXPECT_EQ(e[0].line, 15) << r.toString();
}

}  // namespace
}  // namespace laserbt::bt
