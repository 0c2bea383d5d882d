#include "bt_nodes/node_registry.h"

#include <algorithm>
#include <set>
#include <stdexcept>

namespace laserbt::bt {
namespace {

std::size_t editDistance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      const bool same = std::tolower(static_cast<unsigned char>(a[i - 1])) ==
                        std::tolower(static_cast<unsigned char>(b[j - 1]));
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (same ? 0 : 1)});
      diagonal = up;
    }
  }
  return row[b.size()];
}

}  // namespace

std::size_t typoLimit(std::string_view word);

const PortInfo* NodeManifest::findPort(std::string_view name) const {
  for (const auto& p : ports) {
    if (p.name == name) return &p;
  }
  return nullptr;
}

void NodeRegistry::registerBuilder(NodeManifest manifest, NodeBuilder builder) {
  if (manifest.id.empty()) throw std::invalid_argument("a node ID must not be empty");
  if (nodes_.count(manifest.id)) {
    throw std::invalid_argument("node ID '" + manifest.id + "' is already registered");
  }
  std::set<std::string> names;
  for (const auto& p : manifest.ports) {
    if (!p.type)
      throw std::invalid_argument("port '" + p.name + "' of '" + manifest.id + "' has no type");
    if (p.name.empty() || p.name.front() == '_' || p.name == "name" || p.name == "ID") {
      throw std::invalid_argument("'" + manifest.id + "' declares a reserved port name '" + p.name +
                                  "'");
    }
    if (!names.insert(p.name).second) {
      throw std::invalid_argument("'" + manifest.id + "' declares port '" + p.name + "' twice");
    }
  }
  std::string id = manifest.id;
  nodes_.emplace(std::move(id), Registration{std::make_unique<NodeManifest>(std::move(manifest)),
                                             std::move(builder)});
}

void NodeRegistry::registerSimpleAction(std::string id, SimpleActionNode::Function fn,
                                        PortsList ports, std::string description) {
  NodeManifest m{id, NodeKind::Action, std::move(ports), std::move(description), 0, 0, {}};
  registerBuilder(std::move(m),
                  [fn = std::move(fn)](NodeConfig config) -> std::unique_ptr<TreeNode> {
                    return std::make_unique<SimpleActionNode>(std::move(config), fn);
                  });
}

void NodeRegistry::registerSimpleCondition(std::string id, SimpleConditionNode::Function fn,
                                           PortsList ports, std::string description) {
  NodeManifest m{id, NodeKind::Condition, std::move(ports), std::move(description), 0, 0, {}};
  registerBuilder(std::move(m),
                  [fn = std::move(fn)](NodeConfig config) -> std::unique_ptr<TreeNode> {
                    return std::make_unique<SimpleConditionNode>(std::move(config), fn);
                  });
}

const NodeManifest* NodeRegistry::manifest(std::string_view id) const {
  const auto it = nodes_.find(id);
  return it == nodes_.end() ? nullptr : it->second.manifest.get();
}

void NodeRegistry::setCheck(std::string_view id,
                            std::function<std::string(const StaticNode&)> check) {
  const auto it = nodes_.find(id);
  if (it == nodes_.end()) throw std::invalid_argument("unknown node ID '" + std::string(id) + "'");
  it->second.manifest->check = std::move(check);
}

std::vector<const NodeManifest*> NodeRegistry::manifests() const {
  std::vector<const NodeManifest*> out;
  for (const auto& [id, r] : nodes_) out.push_back(r.manifest.get());
  return out;
}

std::unique_ptr<TreeNode> NodeRegistry::create(std::string_view id, NodeConfig config) const {
  const auto it = nodes_.find(id);
  if (it == nodes_.end()) throw std::invalid_argument("unknown node ID '" + std::string(id) + "'");
  return it->second.builder(std::move(config));
}

std::size_t typoLimit(std::string_view word) { return std::max<std::size_t>(2, word.size() / 3); }

std::string nearestName(std::string_view word, const std::vector<std::string>& candidates) {
  std::string best;
  std::size_t best_d = typoLimit(word) + 1;
  for (const auto& c : candidates) {
    const std::size_t d = editDistance(word, c);
    if (d < best_d) {
      best_d = d;
      best = c;
    }
  }
  return best;
}

std::vector<std::string> NodeRegistry::suggest(std::string_view unknown, std::size_t max) const {
  std::vector<std::pair<std::size_t, std::string>> scored;
  const std::size_t limit = typoLimit(unknown);
  for (const auto& [id, r] : nodes_) {
    const std::size_t d = editDistance(unknown, id);
    if (d <= limit) scored.emplace_back(d, id);
  }
  std::sort(scored.begin(), scored.end());
  std::vector<std::string> out;
  for (std::size_t i = 0; i < scored.size() && i < max; ++i) out.push_back(scored[i].second);
  return out;
}

}  // namespace laserbt::bt
