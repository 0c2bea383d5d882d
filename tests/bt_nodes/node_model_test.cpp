// Editor schema: the Groot2 TreeNodesModel and the XSD generated from the registry.

#include "bt_nodes/node_model.h"

#include <gtest/gtest.h>
#include <tinyxml2.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <string>

#include "tests/bt_nodes/bt_test_support.h"

namespace laserbt::bt {
namespace {

namespace fs = std::filesystem;

class Gripper final : public StatefulActionNode {
 public:
  using StatefulActionNode::StatefulActionNode;
  static PortsList providedPorts() {
    return {InputPort<double>("width", 0.08, "opening [m]"),
            OutputPort<bool>("holding", "an object is held"),
            BidirectionalPort<int>("attempts", "tries so far")};
  }

 protected:
  NodeStatus onStart() override { return NodeStatus::Success; }
  NodeStatus onRunning() override { return NodeStatus::Success; }
  void onHalted() override {}
};

class NodeModelTest : public ::testing::Test {
 protected:
  NodeModelTest() {
    registerBuiltinNodes(registry);
    registry.registerNode<Gripper>("Gripper", "opens or closes the gripper");
    registry.registerSimpleCondition("IsHolding", [](TreeNode&) { return NodeStatus::Success; },
                                     {InputPort<bool>("strict", true, "")});
  }
  // The child element of `parent` named `tag` whose attribute `attr` is `value`.
  static const tinyxml2::XMLElement* find(const tinyxml2::XMLElement* parent, const char* tag,
                                          const char* attr, const std::string& value) {
    for (auto* e = parent->FirstChildElement(tag); e; e = e->NextSiblingElement(tag)) {
      if (const char* v = e->Attribute(attr); v && value == v) return e;
    }
    return nullptr;
  }
  NodeRegistry registry;
};

TEST_F(NodeModelTest, ModelListsEveryNodeWithItsKindElement) {
  tinyxml2::XMLDocument doc;
  const std::string model = writeTreeNodesModel(registry);
  ASSERT_EQ(doc.Parse(model.c_str()), tinyxml2::XML_SUCCESS) << model;
  const auto* root = doc.RootElement();
  ASSERT_NE(root, nullptr);
  EXPECT_STREQ(root->Name(), "root");
  EXPECT_STREQ(root->Attribute("BTCPP_format"), "4");
  const auto* nodes = root->FirstChildElement("TreeNodesModel");
  ASSERT_NE(nodes, nullptr);
  std::map<std::string, std::string> kinds;  // ID -> element name
  std::string previous;
  for (auto* e = nodes->FirstChildElement(); e; e = e->NextSiblingElement()) {
    const std::string id = e->Attribute("ID") ? e->Attribute("ID") : "";
    EXPECT_LT(previous, id) << "sorted by ID";
    previous = id;
    kinds[id] = e->Name();
  }
  EXPECT_EQ(kinds.size(), registry.manifests().size());
  for (const NodeManifest* m : registry.manifests()) {
    EXPECT_EQ(kinds[m->id], std::string(toString(m->kind))) << m->id;
  }
  EXPECT_EQ(kinds["Sequence"], "Control");
  EXPECT_EQ(kinds["Inverter"], "Decorator");
  EXPECT_EQ(kinds["Sleep"], "Action");
  EXPECT_EQ(kinds["ScriptCondition"], "Condition");
  EXPECT_EQ(kinds["IsHolding"], "Condition");
  EXPECT_EQ(kinds["Gripper"], "Action");
}

TEST_F(NodeModelTest, ModelDescribesPortsWithTypeDefaultAndDescription) {
  tinyxml2::XMLDocument doc;
  const std::string model = writeTreeNodesModel(registry);
  ASSERT_EQ(doc.Parse(model.c_str()), tinyxml2::XML_SUCCESS);
  const auto* nodes = doc.RootElement()->FirstChildElement("TreeNodesModel");
  const auto* sleep = find(nodes, "Action", "ID", "Sleep");
  ASSERT_NE(sleep, nullptr);
  const auto* msec = find(sleep, "input_port", "name", "msec");
  ASSERT_NE(msec, nullptr);
  EXPECT_STREQ(msec->Attribute("type"), "int");
  EXPECT_EQ(msec->Attribute("default"), nullptr);
  EXPECT_STREQ(msec->GetText(), "how long to wait [ms]");

  const auto* parallel = find(nodes, "Control", "ID", "Parallel");
  ASSERT_NE(parallel, nullptr);
  const auto* success = find(parallel, "input_port", "name", "success_count");
  ASSERT_NE(success, nullptr);
  EXPECT_STREQ(success->Attribute("default"), "-1");

  const auto* gripper = find(nodes, "Action", "ID", "Gripper");
  ASSERT_NE(gripper, nullptr);
  const auto* width = find(gripper, "input_port", "name", "width");
  ASSERT_NE(width, nullptr);
  EXPECT_STREQ(width->Attribute("type"), "double");
  EXPECT_STREQ(width->Attribute("default"), "0.08");
  EXPECT_STREQ(width->GetText(), "opening [m]");
  const auto* holding = find(gripper, "output_port", "name", "holding");
  ASSERT_NE(holding, nullptr);
  EXPECT_STREQ(holding->Attribute("type"), "bool");
  const auto* attempts = find(gripper, "inout_port", "name", "attempts");
  ASSERT_NE(attempts, nullptr);
  EXPECT_STREQ(attempts->Attribute("type"), "int");
  const auto* meta = gripper->FirstChildElement("MetaFields");
  ASSERT_NE(meta, nullptr);
  ASSERT_NE(meta->FirstChildElement("Metadata"), nullptr);
  EXPECT_STREQ(meta->FirstChildElement("Metadata")->Attribute("description"),
               "opens or closes the gripper");
}

TEST_F(NodeModelTest, ModelEscapesSpecialCharacters) {
  registry.registerSimpleAction(
      "Quote", [](TreeNode&) { return NodeStatus::Success; },
      {InputPort<std::string>("text", std::string("<\"a\" & 'b'>"), "x < y & \"z\"")});
  tinyxml2::XMLDocument doc;
  const std::string model = writeTreeNodesModel(registry);
  ASSERT_EQ(doc.Parse(model.c_str()), tinyxml2::XML_SUCCESS) << model;
  const auto* quote =
      find(doc.RootElement()->FirstChildElement("TreeNodesModel"), "Action", "ID", "Quote");
  ASSERT_NE(quote, nullptr);
  const auto* port = quote->FirstChildElement("input_port");
  ASSERT_NE(port, nullptr);
  EXPECT_STREQ(port->Attribute("default"), "<\"a\" & 'b'>");
  EXPECT_STREQ(port->GetText(), "x < y & \"z\"");
}

TEST_F(NodeModelTest, XsdIsWellFormedAndDeclaresEveryNode) {
  tinyxml2::XMLDocument doc;
  const std::string xsd = writeTreeXsd(registry);
  ASSERT_EQ(doc.Parse(xsd.c_str()), tinyxml2::XML_SUCCESS) << doc.ErrorStr();
  const auto* schema = doc.RootElement();
  ASSERT_NE(schema, nullptr);
  EXPECT_STREQ(schema->Name(), "xs:schema");
  EXPECT_STREQ(schema->Attribute("xmlns:xs"), "http://www.w3.org/2001/XMLSchema");
  ASSERT_NE(find(schema, "xs:element", "name", "root"), nullptr);
  const auto* group = find(schema, "xs:group", "name", "treeNode");
  ASSERT_NE(group, nullptr);
  const auto* choice = group->FirstChildElement("xs:choice");
  ASSERT_NE(choice, nullptr);
  for (const NodeManifest* m : registry.manifests()) {
    const auto* e = find(choice, "xs:element", "name", m->id);
    ASSERT_NE(e, nullptr) << m->id;
    const auto* type = e->FirstChildElement("xs:complexType");
    ASSERT_NE(type, nullptr) << m->id;
    for (const PortInfo& p : m->ports) {
      const auto* a = find(type, "xs:attribute", "name", p.name);
      ASSERT_NE(a, nullptr) << m->id << "." << p.name;
      if (p.required()) {
        EXPECT_STREQ(a->Attribute("use"), "required") << m->id << "." << p.name;
      } else {
        EXPECT_EQ(a->Attribute("use"), nullptr) << m->id << "." << p.name;
      }
    }
    // Every node accepts a name and the pre/post-condition scripts.
    EXPECT_NE(find(type, "xs:attribute", "name", "name"), nullptr) << m->id;
    EXPECT_NE(find(type, "xs:attribute", "name", "_skipIf"), nullptr) << m->id;
  }
  for (const char* tag : {"Action", "Condition", "Control", "Decorator", "SubTree"}) {
    EXPECT_NE(find(choice, "xs:element", "name", tag), nullptr) << tag;
  }
}

TEST_F(NodeModelTest, XsdRequiresExactlyThePortsWithoutDefaults) {
  tinyxml2::XMLDocument doc;
  const std::string xsd = writeTreeXsd(registry);
  ASSERT_EQ(doc.Parse(xsd.c_str()), tinyxml2::XML_SUCCESS);
  const auto* choice =
      find(doc.RootElement(), "xs:group", "name", "treeNode")->FirstChildElement("xs:choice");
  const auto attr = [&](const char* node, const char* port) {
    return find(find(choice, "xs:element", "name", node)->FirstChildElement("xs:complexType"),
                "xs:attribute", "name", port);
  };
  EXPECT_STREQ(attr("Sleep", "msec")->Attribute("use"), "required");
  EXPECT_STREQ(attr("Sleep", "msec")->Attribute("type"), "integerOrReference");
  EXPECT_STREQ(attr("Timeout", "msec")->Attribute("use"), "required");
  EXPECT_EQ(attr("Parallel", "success_count")->Attribute("use"), nullptr);
  EXPECT_STREQ(attr("Gripper", "attempts")->Attribute("use"), "required");
  EXPECT_EQ(attr("Gripper", "holding")->Attribute("use"), nullptr);
  EXPECT_STREQ(attr("Gripper", "holding")->Attribute("type"), "blackboardReference");
  EXPECT_STREQ(attr("Gripper", "width")->Attribute("type"), "decimalOrReference");
  EXPECT_STREQ(attr("Script", "code")->Attribute("use"), "required");
}

// Optional: a real XSD validator on a shipped tree file.
TEST_F(NodeModelTest, ShippedTreeValidatesAgainstTheXsdWithXmllint) {
  if (std::system("xmllint --version > /dev/null 2>&1") != 0)
    GTEST_SKIP() << "xmllint is not installed";
  const fs::path dir =
      fs::temp_directory_path() / ("laserbt_node_model_test_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path xsd = dir / "trees.xsd";
  std::ofstream(xsd) << writeTreeXsd(registry);
  const fs::path tree =
      fs::path(LASERBT_BT_TEST_DATA) / ".." / ".." / ".." / "trees" / "bench" / "tick_bench.xml";
  ASSERT_TRUE(fs::exists(tree)) << tree;
  const std::string command = "xmllint --noout --schema '" + xsd.string() + "' '" + tree.string() +
                              "' > '" + (dir / "out.txt").string() + "' 2>&1";
  const int rc = std::system(command.c_str());
  std::ifstream in(dir / "out.txt");
  const std::string output((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(rc, 0) << output;
  // And a tree missing a required port is rejected.
  const fs::path bad = dir / "bad.xml";
  std::ofstream(bad)
      << "<root BTCPP_format=\"4\"><BehaviorTree ID=\"T\"><Sleep/></BehaviorTree></root>\n";
  EXPECT_NE(std::system(("xmllint --noout --schema '" + xsd.string() + "' '" + bad.string() +
                         "' > /dev/null 2>&1")
                            .c_str()),
            0);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace laserbt::bt
