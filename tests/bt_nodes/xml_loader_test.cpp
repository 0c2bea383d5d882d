// Loading trees from XML: main tree selection, SubTrees, compact and explicit forms, node
// paths, uids and names, and registering custom nodes.

#include "bt_nodes/xml_loader.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <set>
#include <string>
#include <vector>

#include "bt_nodes/tree.h"
#include "tests/bt_nodes/bt_test_support.h"

namespace laserbt::bt {
namespace {

using testing::Harness;

constexpr const char* kTwoTrees = R"(<root BTCPP_format="4" main_tree_to_execute="Second">
  <BehaviorTree ID="First"><AlwaysFailure/></BehaviorTree>
  <BehaviorTree ID="Second"><AlwaysSuccess name="yes"/></BehaviorTree>
</root>)";

class XmlLoaderTest : public ::testing::Test {
 protected:
  Harness h;
};

TEST_F(XmlLoaderTest, MainTreeToExecuteChoosesAmongSeveralTrees) {
  auto tree = h.buildXml(kTwoTrees);
  EXPECT_EQ(tree.mainTreeId(), "Second");
  EXPECT_EQ(tree.root().path(), "Second/yes");
  EXPECT_EQ(tree.tickOnce(), NodeStatus::Success);
  const ValidationReport report = h.loader.validateText(kTwoTrees);
  EXPECT_TRUE(report.ok()) << report.toString();
  EXPECT_EQ(report.main_tree, "Second");
  EXPECT_EQ(report.tree_ids, (std::vector<std::string>{"First", "Second"}));
}

TEST_F(XmlLoaderTest, LoadOptionsMainTreeOverridesTheFile) {
  LoadOptions options;
  options.main_tree = "First";
  XmlLoader loader(h.registry, options);
  auto tree = loader.buildFromText(kTwoTrees, h.clock);
  EXPECT_EQ(tree.mainTreeId(), "First");
  EXPECT_EQ(tree.tickOnce(), NodeStatus::Failure);
}

TEST_F(XmlLoaderTest, ASingleTreeNeedsNoMainTreeAttribute) {
  auto tree = h.buildXml(
      R"(<root BTCPP_format="4"><BehaviorTree ID="Only"><AlwaysSuccess/></BehaviorTree></root>)");
  EXPECT_EQ(tree.mainTreeId(), "Only");
}

TEST_F(XmlLoaderTest, InvalidXmlThrowsLoadErrorWithEveryDiagnostic) {
  try {
    h.build("<Sequence>\n<Sleep/>\n<Nope/>\n</Sequence>");
    FAIL() << "expected LoadError";
  } catch (const LoadError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("<text>:4: error: 'Sleep' needs port 'msec'"), std::string::npos) << what;
    EXPECT_NE(what.find("<text>:5: error: unknown node 'Nope'"), std::string::npos) << what;
    EXPECT_EQ(e.report().diagnostics.size(), 2u) << what;
  }
}

TEST_F(XmlLoaderTest, SubTreeIsInstantiatedWithItsOwnScopeAndRemapping) {
  auto tree = h.buildXml(R"(<root BTCPP_format="4" main_tree_to_execute="Main">
  <BehaviorTree ID="Main">
    <Sequence>
      <SubTree ID="Worker" name="w1" job="{first}"/>
      <SubTree ID="Worker" name="w2" job="{second}"/>
    </Sequence>
  </BehaviorTree>
  <BehaviorTree ID="Worker">
    <Script code="job := 'done'"/>
  </BehaviorTree>
</root>)");
  EXPECT_EQ(tree.tickOnce(), NodeStatus::Success);
  EXPECT_EQ(tree.blackboard().get<std::string>("first"), "done");
  EXPECT_EQ(tree.blackboard().get<std::string>("second"), "done");
  TreeNode* w1 = tree.findNode("Main/Sequence/w1");
  ASSERT_NE(w1, nullptr);
  EXPECT_EQ(w1->kind(), NodeKind::SubTree);
  EXPECT_EQ(dynamic_cast<SubTreeNode*>(w1)->subtreeId(), "Worker");
  EXPECT_NE(tree.findNode("Main/Sequence/w1/Script"), nullptr);
  EXPECT_NE(tree.findNode("Main/Sequence/w2/Script"), nullptr);
  EXPECT_EQ(&tree.findNode("Main/Sequence/w1/Script")->config().blackboard->root(),
            &tree.blackboard());
  EXPECT_NE(tree.findNode("Main/Sequence/w1/Script")->config().blackboard, &tree.blackboard());
}

TEST_F(XmlLoaderTest, CompactAndExplicitFormsBuildTheSameTree) {
  const std::string compact = R"(<Sequence>
      <Inverter><AlwaysFailure/></Inverter>
      <ScriptCondition code="true"/>
      <Sleep msec="0"/>
    </Sequence>)";
  const std::string explicit_form = R"(<Control ID="Sequence">
      <Decorator ID="Inverter"><Action ID="AlwaysFailure"/></Decorator>
      <Condition ID="ScriptCondition" code="true"/>
      <Action ID="Sleep" msec="0"/>
    </Control>)";
  auto a = h.build(compact);
  auto b = h.build(explicit_form);
  ASSERT_EQ(a.nodes().size(), b.nodes().size());
  for (std::size_t i = 0; i < a.nodes().size(); ++i) {
    EXPECT_EQ(a.nodes()[i]->registrationId(), b.nodes()[i]->registrationId());
    EXPECT_EQ(a.nodes()[i]->path(), b.nodes()[i]->path());
    EXPECT_EQ(a.nodes()[i]->kind(), b.nodes()[i]->kind());
  }
  EXPECT_EQ(b.tickOnce(), NodeStatus::Success);
}

TEST_F(XmlLoaderTest, ExplicitFormWithTheWrongKindIsAnError) {
  const auto report =
      h.loader.validateText(testing::mainTree(R"(<Condition ID="AlwaysSuccess"/>)"));
  ASSERT_EQ(report.diagnostics.size(), 1u) << report.toString();
  EXPECT_EQ(report.diagnostics[0].line, 3);
  EXPECT_NE(report.diagnostics[0].message.find("'AlwaysSuccess' is a"), std::string::npos);
  EXPECT_NE(report.diagnostics[0].message.find("not a Condition"), std::string::npos);
}

TEST_F(XmlLoaderTest, PathsAreUniqueAndUidsCountInTreeOrder) {
  auto tree = h.build(R"(<Sequence name="root">
      <AlwaysSuccess/>
      <AlwaysSuccess/>
      <Inverter name="not"><AlwaysSuccess/></Inverter>
      <AlwaysSuccess name="root"/>
    </Sequence>)");
  std::vector<std::string> paths;
  std::vector<int> uids;
  for (TreeNode* n : tree.nodes()) {
    paths.push_back(n->path());
    uids.push_back(n->uid());
  }
  EXPECT_EQ(paths, (std::vector<std::string>{"Main/root", "Main/root/AlwaysSuccess",
                                             "Main/root/AlwaysSuccess#2", "Main/root/not",
                                             "Main/root/not/AlwaysSuccess", "Main/root/root"}));
  EXPECT_EQ(uids, (std::vector<int>{1, 2, 3, 4, 5, 6}));
  EXPECT_EQ(tree.findNode("Main/root/AlwaysSuccess#2")->uid(), 3);
  EXPECT_EQ(tree.findNode("Main/nothing"), nullptr);
}

TEST_F(XmlLoaderTest, NameAttributeNamesTheNodeAndItsOrigin) {
  auto tree = h.build(R"(<Sequence>
      <Sleep name="wait for user" msec="5"/>
    </Sequence>)",
                      nullptr);
  TreeNode* n = tree.findNode("Main/Sequence/wait for user");
  ASSERT_NE(n, nullptr);
  EXPECT_EQ(n->name(), "wait for user");
  EXPECT_EQ(n->registrationId(), "Sleep");
  EXPECT_EQ(n->config().file, "<text>");
  EXPECT_EQ(n->config().line, 4);
  EXPECT_EQ(tree.root().name(), "Sequence");  // no name: the ID
}

TEST_F(XmlLoaderTest, BuildsFromAFile) {
  auto tree = h.loader.buildFromFile(std::string(LASERBT_BT_TEST_DATA) + "/two_step.xml", h.clock);
  EXPECT_EQ(tree.mainTreeId(), "TwoStep");
  EXPECT_EQ(tree.tickOnce(), NodeStatus::Running);
  h.setMs(10);
  EXPECT_EQ(tree.tickOnce(), NodeStatus::Success);
  EXPECT_EQ(tree.blackboard().get<int>("steps"), 2);
  EXPECT_EQ(tree.root().config().file.substr(tree.root().config().file.size() - 12),
            "two_step.xml");
}

TEST_F(XmlLoaderTest, MissingFileIsAnError) {
  const auto report =
      h.loader.validateFile(std::string(LASERBT_BT_TEST_DATA) + "/no_such_file.xml");
  ASSERT_FALSE(report.ok());
  EXPECT_NE(report.diagnostics[0].message.find("cannot open"), std::string::npos)
      << report.toString();
  EXPECT_THROW(
      h.loader.buildFromFile(std::string(LASERBT_BT_TEST_DATA) + "/no_such_file.xml", h.clock),
      LoadError);
}

// ---- registering custom nodes ----

class Counter final : public SyncActionNode {
 public:
  using SyncActionNode::SyncActionNode;
  static PortsList providedPorts() {
    return {InputPort<int>("step", 1, "added on every tick"),
            BidirectionalPort<int>("value", "the count")};
  }

 protected:
  NodeStatus onTick() override {
    const int v = getInput<int>("value").value_or(0) + getInput<int>("step").value();
    return setOutput("value", v) ? NodeStatus::Success : NodeStatus::Failure;
  }
};

class Twice final : public DecoratorNode {
 public:
  using DecoratorNode::DecoratorNode;
  static PortsList providedPorts() { return {}; }

 protected:
  NodeStatus tick() override {
    child_->executeTick();
    child_->resetStatus();
    const NodeStatus s = child_->executeTick();
    child_->resetStatus();
    return s;
  }
};

TEST_F(XmlLoaderTest, RegisterNodeMakesAClassUsable) {
  h.registry.registerNode<Counter>("Counter", "counts");
  h.registry.registerNode<Twice>("Twice");
  const NodeManifest* m = h.registry.manifest("Counter");
  ASSERT_NE(m, nullptr);
  EXPECT_EQ(m->kind, NodeKind::Action);
  EXPECT_EQ(m->description, "counts");
  EXPECT_EQ(m->ports.size(), 2u);
  EXPECT_EQ(h.registry.manifest("Twice")->kind, NodeKind::Decorator);
  EXPECT_EQ(h.registry.manifest("Twice")->min_children, 1);
  EXPECT_EQ(h.registry.manifest("Twice")->max_children, 1);
  auto tree = h.build(R"(<Twice><Counter step="5" value="{n}"/></Twice>)");
  tree.blackboard().set("n", 1);
  EXPECT_EQ(tree.tickOnce(), NodeStatus::Success);
  EXPECT_EQ(tree.blackboard().get<int>("n"), 11);
}

TEST_F(XmlLoaderTest, RegisterSimpleActionAndCondition) {
  int calls = 0;
  h.registry.registerSimpleAction(
      "Greet",
      [&calls](TreeNode& node) {
        ++calls;
        return node.setOutput("greeting", "hello " + node.getInput<std::string>("who").value())
                   ? NodeStatus::Success
                   : NodeStatus::Failure;
      },
      {InputPort<std::string>("who"), OutputPort<std::string>("greeting")}, "says hello");
  h.registry.registerSimpleCondition(
      "IsEven",
      [](TreeNode& node) {
        return node.getInput<int>("n").value() % 2 == 0 ? NodeStatus::Success : NodeStatus::Failure;
      },
      {InputPort<int>("n")});
  EXPECT_EQ(h.registry.manifest("IsEven")->kind, NodeKind::Condition);
  EXPECT_EQ(h.registry.manifest("Greet")->description, "says hello");
  auto tree = h.build(R"(<Sequence><IsEven n="4"/><Greet who="Ada" greeting="{g}"/></Sequence>)");
  EXPECT_EQ(tree.tickOnce(), NodeStatus::Success);
  EXPECT_EQ(tree.blackboard().get<std::string>("g"), "hello Ada");
  EXPECT_EQ(calls, 1);
  auto odd = h.build(R"(<Sequence><IsEven n="3"/><Greet who="Bob" greeting="{g}"/></Sequence>)");
  EXPECT_EQ(odd.tickOnce(), NodeStatus::Failure);
  EXPECT_EQ(calls, 1);
}

TEST_F(XmlLoaderTest, NodesThatBreakTheirContractThrow) {
  h.registry.registerSimpleCondition("Busy", [](TreeNode&) { return NodeStatus::Running; });
  h.registry.registerSimpleAction("SyncBusy", [](TreeNode&) { return NodeStatus::Running; });
  auto c = h.build("<Busy/>");
  EXPECT_THROW(
      {
        try {
          c.tickOnce();
        } catch (const NodeError& e) {
          EXPECT_STREQ(e.what(), "Main/Busy: a condition returned RUNNING");
          throw;
        }
      },
      NodeError);
  auto a = h.build("<SyncBusy/>");
  EXPECT_THROW(
      {
        try {
          a.tickOnce();
        } catch (const NodeError& e) {
          EXPECT_STREQ(e.what(), "Main/SyncBusy: a synchronous action returned RUNNING");
          throw;
        }
      },
      NodeError);
}

TEST_F(XmlLoaderTest, RegistrationMistakesThrowWithTheOffendingName) {
  const auto message = [&](auto register_fn) {
    try {
      register_fn();
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_EQ(message([&] { h.registry.registerNode<Counter>("Sequence"); }),
            "node ID 'Sequence' is already registered");
  EXPECT_EQ(message([&] {
              h.registry.registerSimpleAction("", [](TreeNode&) { return NodeStatus::Success; });
            }),
            "a node ID must not be empty");
  EXPECT_EQ(message([&] {
              h.registry.registerSimpleAction("Bad", [](TreeNode&) { return NodeStatus::Success; },
                                              {InputPort<int>("_x")});
            }),
            "'Bad' declares a reserved port name '_x'");
  EXPECT_EQ(message([&] {
              h.registry.registerSimpleAction("Bad", [](TreeNode&) { return NodeStatus::Success; },
                                              {InputPort<int>("name")});
            }),
            "'Bad' declares a reserved port name 'name'");
  EXPECT_EQ(message([&] {
              h.registry.registerSimpleAction("Bad", [](TreeNode&) { return NodeStatus::Success; },
                                              {InputPort<int>("a"), OutputPort<int>("a")});
            }),
            "'Bad' declares port 'a' twice");
  EXPECT_EQ(h.registry.manifest("Bad"), nullptr);  // nothing was half-registered
  try {
    h.registry.create("Nope", NodeConfig{});
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "unknown node ID 'Nope'");
  }
}

TEST_F(XmlLoaderTest, RegistryListsAndSuggests) {
  const auto all = h.registry.manifests();
  std::vector<std::string> ids;
  for (const auto* m : all) ids.push_back(m->id);
  EXPECT_TRUE(std::is_sorted(ids.begin(), ids.end()));
  for (const char* id :
       {"Sequence", "Fallback", "Parallel", "Sleep", "Timeout", "Switch6", "RunOnce"}) {
    EXPECT_NE(std::find(ids.begin(), ids.end(), id), ids.end()) << id;
  }
  EXPECT_EQ(h.registry.suggest("Sequnce"), (std::vector<std::string>{"Sequence"}));
  EXPECT_EQ(h.registry.suggest("sleep"), (std::vector<std::string>{"Sleep"}));
  EXPECT_TRUE(h.registry.suggest("CompletelyDifferent").empty());
  EXPECT_EQ(h.registry.manifest("Sequence")->min_children, 1);
  EXPECT_EQ(h.registry.manifest("Sequence")->max_children, -1);
  EXPECT_EQ(h.registry.manifest("IfThenElse")->max_children, 3);
}

}  // namespace
}  // namespace laserbt::bt
