// `laserbt nodes --model | --xsd`: the editor schema, generated from the registry.

#include <CLI/CLI.hpp>

#include <iostream>

#include "apps/commands.h"
#include "apps/registry.h"
#include "bt_nodes/node_model.h"

namespace laserbt::apps {

void addNodesCommand(CLI::App& app, CommandResult& result) {
  auto* cmd = app.add_subcommand("nodes", "Print the node model (Groot2 TreeNodesModel) or an XSD");
  auto model = std::make_shared<bool>(false);
  auto xsd = std::make_shared<bool>(false);
  auto* m = cmd->add_flag("--model", *model, "Groot2 TreeNodesModel document");
  auto* x = cmd->add_flag("--xsd", *xsd, "XML Schema for tree files");
  m->excludes(x);
  cmd->callback([model, xsd, &result] {
    const bt::NodeRegistry registry = makeRegistry();
    if (*xsd) {
      std::cout << bt::writeTreeXsd(registry);
    } else if (*model) {
      std::cout << bt::writeTreeNodesModel(registry);
    } else {
      for (const bt::NodeManifest* n : registry.manifests()) {
        std::cout << bt::toString(n->kind) << "\t" << n->id << "\t" << n->description << "\n";
      }
    }
    result.exit_code = 0;
  });
}

}  // namespace laserbt::apps
