// `laserbt validate FILE...`: compiler-style diagnostics ("FILE:LINE: error: message") for tree
// files, keyboard layouts, scenario files and world files, told apart by their root element;
// exit 1 when any is invalid.

#include <CLI/CLI.hpp>

#include <iostream>

#include "apps/commands.h"
#include "apps/registry.h"
#include "apps/scenario/scenario_file.h"
#include "bt_nodes/xml_loader.h"
#include "drivers/sim/world/world_file.h"
#include "perception/keyboard_layout.h"

namespace laserbt::apps {
namespace {

/// Checks a tree file; true when valid.
bool validateTree(const bt::XmlLoader& loader, const std::string& f) {
  const bt::ValidationReport report = loader.validateFile(f);
  std::cerr << report.toString();
  if (!report.ok()) return false;
  std::cout << f << ": ok (main tree '" << report.main_tree << "', " << report.tree_ids.size()
            << (report.tree_ids.size() == 1 ? " tree)" : " trees)") << "\n";
  return true;
}

/// A scenario: its own checks (objects, buttons, marks, files), then the tree it runs.
bool validateScenario(const bt::XmlLoader& loader, const std::string& f) {
  const auto issues = scenario::validateScenarioFile(f);
  for (const auto& i : issues) std::cerr << i.toString() << "\n";
  if (!issues.empty()) return false;
  const scenario::Scenario s = scenario::loadScenarioFile(f);
  const bt::ValidationReport report = loader.validateFile(s.tree);
  std::cerr << report.toString();
  if (!report.ok()) {
    std::cerr << f << ": error: the scenario's tree '" << s.tree.string() << "' is invalid\n";
    return false;
  }
  std::cout << f << ": ok (scenario '" << s.name << "', " << s.steps.size() << " steps, tree "
            << s.tree.filename().string() << ")\n";
  return true;
}

bool validateLayout(const std::string& f) {
  try {
    const perception::KeyboardLayout layout = perception::loadKeyboardLayout(f);
    std::cout << f << ": ok (keyboard '" << layout.name << "', " << layout.buttons.size()
              << " buttons)\n";
    return true;
  } catch (const perception::LayoutError& e) {
    std::cerr << e.what() << "\n";
    return false;
  }
}

bool validateWorld(const std::string& f) {
  try {
    const drivers::sim::world::WorldDescription w = drivers::sim::world::loadWorldFile(f);
    std::cout << f << ": ok (world '" << w.name << "', " << w.objects.size() << " objects)\n";
    return true;
  } catch (const drivers::sim::world::WorldFileError& e) {
    std::cerr << e.what() << "\n";
    return false;
  }
}

}  // namespace

void addValidateCommand(CLI::App& app, CommandResult& result) {
  auto* cmd = app.add_subcommand(
      "validate", "Check tree, keyboard layout, scenario and world files (by root element)");
  auto files = std::make_shared<std::vector<std::string>>();
  cmd->add_option("FILE", *files,
                  "Files: trees (<root>), keyboard layouts (<keyboard>), scenarios (<scenario>), "
                  "worlds (<world>)")
      ->required();
  cmd->callback([files, &result] {
    const bt::NodeRegistry registry = makeRegistry();
    const bt::XmlLoader loader(registry);
    int invalid = 0;
    for (const auto& f : *files) {
      const scenario::RootElement root = scenario::rootElementOf(f);
      bool ok = false;
      if (root.name == "keyboard") {
        ok = validateLayout(f);
      } else if (root.name == "scenario") {
        ok = validateScenario(loader, f);
      } else if (root.name == "world") {
        ok = validateWorld(f);
      } else if (root.name.empty() || root.name == "root") {
        ok = validateTree(loader, f);  // also reports unreadable and malformed files
      } else {
        std::cerr << f << ":" << root.line << ": error: unknown root element <" << root.name
                  << ">; expected <root> (a tree), <keyboard> (a layout), <scenario> or <world>\n";
      }
      if (!ok) ++invalid;
    }
    if (invalid > 0) std::cout << invalid << " of " << files->size() << " files invalid\n";
    result.exit_code = invalid > 0 ? 1 : 0;
  });
}

}  // namespace laserbt::apps
