// <include path="..."> in tree files: relative paths, nesting, missing files, cycles, allowed
// folders and diamonds. Fixtures live in tests/bt_nodes/data/include/.

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include "bt_nodes/xml_loader.h"
#include "tests/bt_nodes/bt_test_support.h"

namespace laserbt::bt {
namespace {

namespace fs = std::filesystem;
using testing::Harness;

const fs::path kData = fs::path(LASERBT_BT_TEST_DATA) / "include";

bool endsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() &&
         s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

class IncludeTest : public ::testing::Test {
 protected:
  std::vector<Diagnostic> errors(const ValidationReport& r) {
    std::vector<Diagnostic> out;
    for (const auto& d : r.diagnostics) {
      if (d.severity == Diagnostic::Severity::Error) out.push_back(d);
    }
    return out;
  }
  Harness h;
};

TEST_F(IncludeTest, NestedIncludesResolveRelativeToTheIncludingFile) {
  const auto report = h.loader.validateFile(kData / "main.xml");
  EXPECT_TRUE(report.ok()) << report.toString();
  EXPECT_TRUE(report.diagnostics.empty()) << report.toString();
  auto ids = report.tree_ids;
  std::sort(ids.begin(), ids.end());
  EXPECT_EQ(ids, (std::vector<std::string>{"Common", "Leaf", "Main"}));
  auto tree = h.loader.buildFromFile(kData / "main.xml", h.clock);
  EXPECT_EQ(tree.tickOnce(), NodeStatus::Success);
  EXPECT_EQ(tree.blackboard().get<std::string>("trace"), "leaf,common,main");
  // Nodes remember the file they came from.
  const TreeNode* leaf = tree.findNode("Main/Sequence/Common/Sequence/Leaf/Script");
  ASSERT_NE(leaf, nullptr);
  EXPECT_TRUE(endsWith(leaf->config().file, "sub/leaf.xml")) << leaf->config().file;
  EXPECT_EQ(leaf->config().line, 4);
}

TEST_F(IncludeTest, IncludesDoNotDependOnTheWorkingDirectory) {
  const fs::path old = fs::current_path();
  fs::current_path(fs::temp_directory_path());
  const auto report = h.loader.validateFile(kData / "main.xml");
  fs::current_path(old);
  EXPECT_TRUE(report.ok()) << report.toString();
}

TEST_F(IncludeTest, MissingIncludeIsReportedAtTheIncludeLine) {
  const auto r = h.loader.validateFile(kData / "errors" / "missing.xml");
  const auto e = errors(r);
  ASSERT_EQ(e.size(), 2u) << r.toString();
  EXPECT_TRUE(endsWith(e[0].file, "missing.xml")) << e[0].file;
  EXPECT_EQ(e[0].line, 4);
  EXPECT_NE(e[0].message.find("included file 'not_there.xml' does not exist"), std::string::npos)
      << e[0].message;
  EXPECT_EQ(e[1].line, 5);
  EXPECT_EQ(e[1].message, "<include> needs a path attribute");
}

TEST_F(IncludeTest, ErrorsInsideAnIncludedFileNameThatFile) {
  const auto r = h.loader.validateFile(kData / "errors" / "bad_inside.xml");
  const auto e = errors(r);
  ASSERT_EQ(e.size(), 1u) << r.toString();
  EXPECT_TRUE(endsWith(e[0].file, "broken.xml")) << e[0].file;
  EXPECT_EQ(e[0].line, 4);
  EXPECT_NE(e[0].message.find("'soon' is not a valid int"), std::string::npos);
  EXPECT_TRUE(endsWith(e[0].toString().substr(0, e[0].toString().find(": error")), "broken.xml:4"))
      << e[0].toString();
}

TEST_F(IncludeTest, IncludeCycleListsTheChain) {
  const auto r = h.loader.validateFile(kData / "cycle" / "a.xml");
  const auto e = errors(r);
  ASSERT_EQ(e.size(), 1u) << r.toString();
  EXPECT_TRUE(endsWith(e[0].file, "b.xml")) << e[0].file;
  EXPECT_EQ(e[0].line, 5);
  EXPECT_EQ(e[0].message, "include cycle: a.xml -> b.xml -> a.xml");
}

TEST_F(IncludeTest, IncludeOutsideTheAllowedFoldersIsAnError) {
  const auto r = h.loader.validateFile(kData / "escape" / "top.xml");
  const auto e = errors(r);
  ASSERT_FALSE(e.empty()) << r.toString();
  EXPECT_TRUE(endsWith(e[0].file, "top.xml"));
  EXPECT_EQ(e[0].line, 4);
  EXPECT_NE(e[0].message.find("include '../shared/library.xml' resolves to"), std::string::npos)
      << e[0].message;
  EXPECT_NE(e[0].message.find("outside the allowed folders"), std::string::npos) << e[0].message;
}

TEST_F(IncludeTest, IncludeRootsAllowOtherFolders) {
  LoadOptions options;
  options.include_roots = {kData / "shared"};
  XmlLoader loader(h.registry, options);
  const auto r = loader.validateFile(kData / "escape" / "top.xml");
  EXPECT_TRUE(r.ok()) << r.toString();
  auto tree = loader.buildFromFile(kData / "escape" / "top.xml", h.clock);
  EXPECT_EQ(tree.tickOnce(), NodeStatus::Success);
  // A root that is a sibling with a common name prefix does not count.
  LoadOptions prefix;
  prefix.include_roots = {kData / "sha"};
  EXPECT_FALSE(XmlLoader(h.registry, prefix).validateFile(kData / "escape" / "top.xml").ok());
}

TEST_F(IncludeTest, DiamondIncludesAreReadOnce) {
  const auto r = h.loader.validateFile(kData / "diamond" / "top.xml");
  EXPECT_TRUE(r.ok()) << r.toString();
  EXPECT_EQ(std::count(r.tree_ids.begin(), r.tree_ids.end(), "Base"), 1);
  auto bb = Blackboard::create();
  bb->set("visits", 0);
  auto tree = h.loader.buildFromFile(kData / "diamond" / "top.xml", h.clock, bb);
  EXPECT_EQ(tree.tickOnce(), NodeStatus::Success);
  EXPECT_EQ(bb->get<int>("visits"), 2);  // Base runs once through Left and once through Right
}

TEST_F(IncludeTest, RosPackageIncludesAreRefused) {
  const auto r = h.loader.validateText(R"(<root BTCPP_format="4">
  <include ros_pkg="my_pkg" path="trees/x.xml"/>
  <BehaviorTree ID="Main"><AlwaysSuccess/></BehaviorTree>
</root>)");
  const auto e = errors(r);
  ASSERT_EQ(e.size(), 1u) << r.toString();
  EXPECT_EQ(e[0].line, 2);
  EXPECT_NE(e[0].message.find("needs ROS"), std::string::npos);
}

TEST_F(IncludeTest, IncludingAFolderIsAnError) {
  const fs::path old = fs::current_path();
  fs::current_path(kData);
  const auto r = h.loader.validateText(R"(<root BTCPP_format="4">
  <include path="sub"/>
  <BehaviorTree ID="Main"><AlwaysSuccess/></BehaviorTree>
</root>)");
  fs::current_path(old);
  const auto e = errors(r);
  ASSERT_EQ(e.size(), 1u) << r.toString();
  EXPECT_EQ(e[0].line, 2);
  EXPECT_NE(e[0].message.find("is a folder, not a tree file"), std::string::npos) << e[0].message;
}

}  // namespace
}  // namespace laserbt::bt
