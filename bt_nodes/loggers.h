#pragma once
// Loggers that follow a tree's status changes: a console printer, and a transition log file
// (CSV: time_s,path,from,to) that tools can read back with readTransitionLog().

#include <filesystem>
#include <fstream>
#include <iosfwd>
#include <string>
#include <vector>

#include "bt_nodes/tree.h"

namespace laserbt::bt {

/// Prints "[  1.230 s] MainTree/Sequence/Sleep  IDLE -> RUNNING" for every change.
class ConsoleLogger {
 public:
  /// Subscribes to the tree; `out` must outlive the tree's ticking.
  ConsoleLogger(Tree& tree, std::ostream& out);

 private:
  Subscription subscription_;
};

/// One line of a transition log.
struct Transition {
  double time_s = 0.0;  ///< clock time of the change [s]
  std::string path;
  NodeStatus from = NodeStatus::Idle;
  NodeStatus to = NodeStatus::Idle;
};

/// Appends every status change of the tree to a CSV file. Throws std::runtime_error when the
/// file cannot be opened. Lines are flushed when the logger is destroyed or flush() is called.
class FileTransitionLogger {
 public:
  FileTransitionLogger(Tree& tree, const std::filesystem::path& file);
  void flush();

 private:
  std::ofstream out_;
  Subscription subscription_;
};

/// Reads a file written by FileTransitionLogger. Throws std::runtime_error naming the file and
/// line of a malformed entry.
std::vector<Transition> readTransitionLog(const std::filesystem::path& file);

}  // namespace laserbt::bt
