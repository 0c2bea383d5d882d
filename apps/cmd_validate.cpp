// `laserbt validate FILE...`: compiler-style diagnostics for tree files; exit 1 when any is
// invalid.

#include <CLI/CLI.hpp>

#include <iostream>

#include "apps/commands.h"
#include "apps/registry.h"
#include "bt_nodes/xml_loader.h"

namespace laserbt::apps {

void addValidateCommand(CLI::App& app, CommandResult& result) {
  auto* cmd = app.add_subcommand("validate", "Check tree files against the node registry");
  auto files = std::make_shared<std::vector<std::string>>();
  cmd->add_option("FILE", *files, "Tree files (BehaviorTree.CPP v4 XML)")->required();
  cmd->callback([files, &result] {
    const bt::NodeRegistry registry = makeRegistry();
    const bt::XmlLoader loader(registry);
    int invalid = 0;
    for (const auto& f : *files) {
      const bt::ValidationReport report = loader.validateFile(f);
      std::cerr << report.toString();
      if (report.ok()) {
        std::cout << f << ": ok (main tree '" << report.main_tree << "', " << report.tree_ids.size()
                  << (report.tree_ids.size() == 1 ? " tree)" : " trees)") << "\n";
      } else {
        ++invalid;
      }
    }
    if (invalid > 0) std::cout << invalid << " of " << files->size() << " files invalid\n";
    result.exit_code = invalid > 0 ? 1 : 0;
  });
}

}  // namespace laserbt::apps
