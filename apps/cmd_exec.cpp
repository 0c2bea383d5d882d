// `laserbt exec FILE [--tree ID] [--set KEY=VALUE]... [--max-ticks N] [--tick-ms MS] [--json]`:
// runs a tree on simulated time until it ends, printing every status change.
// Exit: 0 SUCCESS, 1 FAILURE (or a node error), 2 not run (invalid file, bad --set, max ticks,
// or the whole tree skipped).

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <iostream>

#include "apps/commands.h"
#include "apps/registry.h"
#include "bt_nodes/loggers.h"
#include "bt_nodes/xml_loader.h"

namespace laserbt::apps {
namespace {

nlohmann::json toJson(const std::any& v) {
  if (!v.has_value()) return nullptr;
  if (const bool* b = std::any_cast<bool>(&v)) return *b;
  if (const int* i = std::any_cast<int>(&v)) return *i;
  if (const std::int64_t* l = std::any_cast<std::int64_t>(&v)) return *l;
  if (const double* d = std::any_cast<double>(&v)) return *d;
  if (const std::string* s = std::any_cast<std::string>(&v)) return *s;
  if (auto text = bt::formatAny(v)) return *text;
  return "<" + std::string(v.type().name()) + ">";
}

struct ExecOptions {
  std::string file;
  std::string tree;
  std::vector<std::string> sets;
  long max_ticks = 100000;
  int tick_ms = 10;
  bool json = false;
};

int runExec(const ExecOptions& o) {
  const bt::NodeRegistry registry = makeRegistry();
  bt::LoadOptions load;
  load.main_tree = o.tree;
  const bt::XmlLoader loader(registry, load);
  ManualClock clock;
  auto blackboard = bt::Blackboard::create();
  std::optional<bt::Tree> tree;
  try {
    tree.emplace(loader.buildFromFile(o.file, clock, blackboard));
  } catch (const bt::LoadError& e) {
    std::cerr << e.report().toString();
    return 2;
  } catch (const std::exception& e) {
    std::cerr << o.file << ": error: " << e.what() << "\n";
    return 2;
  }
  for (const auto& kv : o.sets) {
    const auto eq = kv.find('=');
    if (eq == std::string::npos || eq == 0) {
      std::cerr << "laserbt exec: --set needs KEY=VALUE, got '" << kv << "'\n";
      return 2;
    }
    try {
      blackboard->set(kv.substr(0, eq), kv.substr(eq + 1));
    } catch (const std::exception& e) {
      std::cerr << "laserbt exec: --set " << kv << ": " << e.what() << "\n";
      return 2;
    }
  }
  bt::ConsoleLogger logger(*tree, std::cout);
  bt::NodeStatus status = bt::NodeStatus::Idle;
  long ticks = 0;
  std::string error;
  try {
    while (ticks < o.max_ticks) {
      ++ticks;
      status = tree->tickOnce();
      if (status != bt::NodeStatus::Running) break;
      clock.advance(std::chrono::milliseconds(o.tick_ms));
    }
  } catch (const bt::NodeError& e) {
    error = e.what();
    status = bt::NodeStatus::Failure;
    std::cerr << o.file << ": error: " << error << "\n";
  }
  int exit_code = 0;
  if (status == bt::NodeStatus::Running) {
    std::cerr << "laserbt exec: still RUNNING after " << ticks << " ticks (--max-ticks); halted\n";
    tree->haltTree();
    exit_code = 2;
  } else if (status == bt::NodeStatus::Failure) {
    exit_code = 1;
  } else if (status == bt::NodeStatus::Skipped) {
    exit_code = 2;
  }
  std::cout << "status " << bt::toString(status) << " after " << ticks << " ticks ("
            << toSeconds(clock.now()) << " s simulated)\n";
  if (o.json) {
    nlohmann::json bb = nlohmann::json::object();
    for (const auto& key : blackboard->localKeys()) {
      if (const bt::Entry* e = blackboard->getEntry(key)) bb[key] = toJson(e->getAny());
    }
    nlohmann::json out{
        {"status", std::string(bt::toString(status))}, {"ticks", ticks}, {"blackboard", bb}};
    if (!error.empty()) out["error"] = error;
    std::cout << out.dump() << "\n";
  }
  return exit_code;
}

}  // namespace

void addExecCommand(CLI::App& app, CommandResult& result) {
  auto* cmd = app.add_subcommand("exec", "Run a tree on simulated time until it ends");
  auto o = std::make_shared<ExecOptions>();
  cmd->add_option("FILE", o->file, "Tree file")->required();
  cmd->add_option("--tree", o->tree, "BehaviorTree ID to run (default: the file's main tree)");
  cmd->add_option("--set", o->sets, "Seed the blackboard: KEY=VALUE (repeatable)");
  cmd->add_option("--max-ticks", o->max_ticks, "Give up after this many ticks")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--tick-ms", o->tick_ms, "Simulated time between ticks [ms]")
      ->check(CLI::Range(1, 60000));
  cmd->add_flag("--json", o->json, "End with a JSON line: status, ticks, blackboard");
  cmd->callback([o, &result] { result.exit_code = runExec(*o); });
}

}  // namespace laserbt::apps
