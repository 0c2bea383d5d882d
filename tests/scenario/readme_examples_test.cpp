// The caregiver guide (trees/README.md) and the scenario schema (trees/scenarios/README.md):
// every XML example is saved under the name the guide gives it in a copy of trees/, checked
// like `laserbt validate` checks it, and every scenario among them runs and passes. The error
// text and the files the guide's commands name are checked too.

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "apps/registry.h"
#include "apps/scenario/scenario_file.h"
#include "apps/scenario/scenario_runner.h"
#include "bt_nodes/xml_loader.h"
#include "perception/keyboard_layout.h"

namespace laserbt::apps::scenario {
namespace {

namespace fs = std::filesystem;
const fs::path kTrees = LASERBT_TREES_DIR;

std::string readText(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

struct Block {
  std::string file;  // from the "<!-- file: X -->" line before it; empty when none
  std::string lang;
  std::string text;
};

std::vector<Block> blocksOf(const std::string& markdown) {
  std::vector<Block> out;
  std::istringstream in(markdown);
  std::string line, pending_file;
  const std::regex marker(R"(<!-- file: (\S+) -->)");
  while (std::getline(in, line)) {
    std::smatch m;
    if (std::regex_match(line, m, marker)) {
      pending_file = m[1];
      continue;
    }
    if (line.rfind("```", 0) == 0 && line.size() > 3) {
      Block b{pending_file, line.substr(3), ""};
      while (std::getline(in, line) && line.rfind("```", 0) != 0) b.text += line + "\n";
      out.push_back(b);
    }
    if (!line.empty()) pending_file.clear();
  }
  return out;
}

/// A fresh copy of trees/ with the guide's files saved into it.
class ReadmeExamples : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::temp_directory_path() / ("laserbt_readme_" + std::to_string(::getpid()));
    fs::remove_all(root_);
    fs::create_directories(root_);
    fs::copy(kTrees, root_ / "trees", fs::copy_options::recursive);
    blocks_ = blocksOf(readText(kTrees / "README.md"));
    for (const Block& b : blocks_) {
      if (b.lang == "xml" && !b.file.empty()) std::ofstream(root_ / "trees" / b.file) << b.text;
    }
  }
  void TearDown() override { fs::remove_all(root_); }

  fs::path root_;
  std::vector<Block> blocks_;
};

TEST_F(ReadmeExamples, EveryXmlBlockNamesItsFileAndIsValid) {
  const bt::NodeRegistry registry = makeRegistry();
  const bt::XmlLoader loader(registry);
  int checked = 0;
  for (const Block& b : blocks_) {
    if (b.lang != "xml") continue;
    ASSERT_FALSE(b.file.empty()) << "an XML example without a '<!-- file: -->' line:\n" << b.text;
    const fs::path f = root_ / "trees" / b.file;
    const std::string root = rootElementOf(f).name;
    if (root == "keyboard") {
      EXPECT_NO_THROW(perception::loadKeyboardLayout(f.string())) << b.file;
    } else if (root == "root") {
      const bt::ValidationReport r = loader.validateFile(f);
      EXPECT_TRUE(r.ok()) << b.file << "\n" << r.toString();
    } else if (root == "scenario") {
      for (const auto& i : validateScenarioFile(f)) ADD_FAILURE() << i.toString();
      const ScenarioResult r = runScenarioFile(f);
      for (const auto& s : r.steps) {
        if (!s.passed) ADD_FAILURE() << b.file << ": " << formatStep(s);
      }
      EXPECT_TRUE(r.passed) << b.file;
    } else {
      ADD_FAILURE() << b.file << ": unexpected root element <" << root << ">";
    }
    ++checked;
  }
  EXPECT_EQ(checked, 4);
}

TEST_F(ReadmeExamples, TheQuotedErrorIsWhatValidateSays) {
  std::string tree;
  for (const Block& b : blocks_) {
    if (b.file == "my_interface.xml") tree = b.text;
  }
  ASSERT_FALSE(tree.empty());
  const auto at = tree.find("dwell=\"1.0\"");
  ASSERT_NE(at, std::string::npos);
  tree.replace(at, 5, "dwel");
  const fs::path f = root_ / "trees" / "my_interface.xml";
  std::ofstream(f) << tree;
  const bt::NodeRegistry registry = makeRegistry();
  const bt::ValidationReport r = bt::XmlLoader(registry).validateFile(f);
  ASSERT_FALSE(r.ok());
  const std::string quoted = ":10: error: 'OnButton' has no port 'dwel'; did you mean 'dwell'?";
  EXPECT_NE(r.toString().find(quoted), std::string::npos) << r.toString();
  // The guide quotes it too (wrapped over two lines).
  const std::string readme = readText(kTrees / "README.md");
  EXPECT_NE(readme.find("`my_interface.xml:10: error: 'OnButton' has no port 'dwel'; did\nyou "
                        "mean 'dwell'?`"),
            std::string::npos);
}

TEST_F(ReadmeExamples, EveryFileACommandNamesExists) {
  std::vector<Block> all = blocks_;
  for (const Block& b : blocksOf(readText(kTrees / "scenarios/README.md"))) all.push_back(b);
  const std::regex path(R"(trees/[A-Za-z0-9_/.*-]+\.xml)");
  int named = 0;
  for (const Block& b : all) {
    if (b.lang != "sh") continue;
    for (auto it = std::sregex_iterator(b.text.begin(), b.text.end(), path);
         it != std::sregex_iterator(); ++it) {
      const std::string p = it->str();
      if (p.find('*') != std::string::npos) continue;  // a glob: the shipped suite
      EXPECT_TRUE(fs::exists(root_ / p)) << p;
      ++named;
    }
  }
  EXPECT_GE(named, 6);
}

TEST(ScenarioReadme, ItsExampleScenarioIsValidAndPasses) {
  const auto blocks = blocksOf(readText(kTrees / "scenarios/README.md"));
  int ran = 0;
  for (const Block& b : blocks) {
    if (b.lang != "xml") continue;
    const Scenario s = parseScenario(b.text, "scenarios/README.md", kTrees / "scenarios");
    const ScenarioResult r = runScenario(s);
    for (const auto& step : r.steps) {
      if (!step.passed) ADD_FAILURE() << formatStep(step);
    }
    EXPECT_TRUE(r.passed);
    ++ran;
  }
  EXPECT_EQ(ran, 1);
}

}  // namespace
}  // namespace laserbt::apps::scenario
