#pragma once
// Internal to the XML loader: the parsed form of a set of tree files, checked before any node is
// built. Not part of the public interface.

#include <filesystem>
#include <string>
#include <vector>

#include "bt_nodes/xml_loader.h"

namespace laserbt::bt::xml {

struct Element {
  std::string tag;
  std::vector<std::pair<std::string, std::string>> attributes;
  int line = 0;
  int file = 0;  ///< index into Document::files
  std::vector<Element> children;
  const std::string* attribute(std::string_view name) const;
};

struct TreeDefinition {
  std::string id;
  int file = 0;
  int line = 0;
  std::vector<Element> roots;  ///< valid trees have exactly one
};

struct Document {
  std::vector<std::string> files;  ///< names as shown in messages
  std::vector<TreeDefinition> trees;
  std::string main_tree_attribute;  ///< main_tree_to_execute of the top file
  int main_line = 0;
  std::vector<Diagnostic> diagnostics;

  void error(int file, int line, std::string message);
  void warning(int file, int line, std::string message);
  const TreeDefinition* findTree(std::string_view id) const;
};

/// Parses the top file (from disk when `text` is null) and its includes.
Document parse(const std::filesystem::path& path, const std::string* text,
               const LoadOptions& options);

/// Checks the document against the registry; adds diagnostics; returns the main tree ID.
std::string validate(Document& doc, const NodeRegistry& registry, const LoadOptions& options);

/// If element is a node, the node ID it names and whether the explicit form was used.
struct NodeId {
  std::string id;
  bool explicit_form = false;
  std::optional<NodeKind> explicit_kind;
};
NodeId nodeIdOf(const Element& e);

/// Instantiates a validated document.
Tree build(const Document& doc, const std::string& main_tree, const NodeRegistry& registry,
           const Clock& clock, Blackboard::Ptr blackboard);

}  // namespace laserbt::bt::xml
