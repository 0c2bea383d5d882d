#pragma once
// Loading trees from BehaviorTree.CPP v4 XML. Every mistake in a file is reported when it is
// loaded, compiler-style ("FILE:LINE: error: message"), and all of a file's errors are reported,
// not just the first. Loading never crashes or hangs on hostile input.

#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "bt_nodes/node_registry.h"
#include "bt_nodes/tree.h"
#include "core/clock.h"

namespace laserbt::bt {

struct Diagnostic {
  enum class Severity { Error, Warning };
  Severity severity = Severity::Error;
  std::string file;
  int line = 0;
  std::string message;
  /// "FILE:LINE: error: message" (or "warning:").
  std::string toString() const;
};

struct LoadOptions {
  /// Folders <include> may read from, besides the folder of the file being loaded (and its
  /// sub-folders). An include that resolves outside all of them is an error.
  std::vector<std::filesystem::path> include_roots;
  /// The tree to run; overrides main_tree_to_execute. Empty: the file's choice.
  std::string main_tree;
  /// Files larger than this are refused with a clear message [bytes].
  std::size_t max_file_bytes = 64u * 1024u * 1024u;
};

struct ValidationReport {
  std::vector<Diagnostic> diagnostics;
  std::string main_tree;              ///< the tree that would run (empty when unknown)
  std::vector<std::string> tree_ids;  ///< every BehaviorTree found, includes too
  std::vector<std::string> files;     ///< every file read, the loaded one first, then includes
  bool ok() const;                    ///< no errors (warnings allowed)
  std::string toString() const;       ///< one diagnostic per line
};

/// Thrown by the build functions when the XML is invalid; what() lists every diagnostic.
class LoadError : public std::runtime_error {
 public:
  explicit LoadError(ValidationReport report);
  const ValidationReport& report() const { return report_; }

 private:
  ValidationReport report_;
};

class XmlLoader {
 public:
  explicit XmlLoader(const NodeRegistry& registry, LoadOptions options = {});

  /// Parses a file and its includes and checks everything against the registry.
  ValidationReport validateFile(const std::filesystem::path& file) const;
  /// The same for XML held in memory; `file_name` is used in messages and includes resolve
  /// relative to the current folder.
  ValidationReport validateText(std::string_view xml,
                                const std::string& file_name = "<text>") const;

  /// Validates, then instantiates the main tree on `clock`. `blackboard` becomes the main
  /// tree's scope (a new one when null). Throws LoadError when the XML is invalid.
  Tree buildFromFile(const std::filesystem::path& file, const Clock& clock,
                     Blackboard::Ptr blackboard = nullptr) const;
  Tree buildFromText(std::string_view xml, const Clock& clock, Blackboard::Ptr blackboard = nullptr,
                     const std::string& file_name = "<text>") const;

 private:
  const NodeRegistry& registry_;
  LoadOptions options_;
};

}  // namespace laserbt::bt
