// Instantiating a validated tree document: nodes, port bindings, SubTree scopes.

#include <set>

#include "bt_nodes/script_hooks.h"
#include "bt_nodes/xml_document.h"

namespace laserbt::bt::xml {
namespace {

class Builder {
 public:
  Builder(const Document& doc, const NodeRegistry& registry, const Clock& clock)
      : doc_(doc), registry_(registry), clock_(clock) {}

  Tree build(const std::string& main, Blackboard::Ptr blackboard) {
    const TreeDefinition* t = doc_.findTree(main);
    if (!t || t->roots.size() != 1) throw std::logic_error("build() needs a validated document");
    if (!blackboard) blackboard = Blackboard::create();
    blackboards_.push_back(blackboard);
    auto root = node(t->roots.front(), *blackboard, main);
    return Tree(std::move(root), std::move(blackboards_), main);
  }

 private:
  std::unique_ptr<TreeNode> node(const Element& e, Blackboard& scope,
                                 const std::string& parent_path) {
    const NodeId nid = nodeIdOf(e);
    NodeConfig config;
    config.registration_id = nid.id;
    const std::string* name = e.attribute("name");
    config.name = name && !name->empty() ? *name : nid.id;
    config.path = uniquePath(parent_path + "/" + config.name);
    config.uid = next_uid_++;
    config.file = doc_.files[e.file];
    config.line = e.line;
    config.blackboard = &scope;
    config.clock = &clock_;
    config.hooks = hooks(e);
    if (nid.explicit_kind == NodeKind::SubTree) return subtree(e, nid.id, std::move(config), scope);

    const NodeManifest& m = *registry_.manifest(nid.id);
    for (const PortInfo& p : m.ports) {
      PortBinding b;
      b.info = &p;
      const std::string* given = e.attribute(p.name);
      if (given) {
        b.text = *given;
      } else if (p.default_value) {
        b.text = *p.default_value;
      } else {
        config.ports.push_back(std::move(b));
        continue;
      }
      if (const auto key = blackboardKey(b.text)) {
        const bool text_input =
            p.direction == PortDirection::Input && p.type->type == typeid(std::string);
        b.entry = &scope.getOrCreateEntry(*key, text_input ? typeInfo<AnyType>() : *p.type);
      } else if (p.direction != PortDirection::Output) {
        b.literal = p.type->parse(b.text);
      }
      config.ports.push_back(std::move(b));
    }
    std::unique_ptr<TreeNode> n = registry_.create(nid.id, std::move(config));
    if (auto* control = dynamic_cast<ControlNode*>(n.get())) {
      for (const auto& c : e.children) control->addChild(node(c, scope, n->path()));
    } else if (auto* decorator = dynamic_cast<DecoratorNode*>(n.get())) {
      decorator->setChild(node(e.children.front(), scope, n->path()));
    }
    return n;
  }

  std::unique_ptr<TreeNode> subtree(const Element& e, const std::string& id, NodeConfig config,
                                    Blackboard& scope) {
    const TreeDefinition& t = *doc_.findTree(id);
    auto child_scope = Blackboard::create(shared(scope));
    blackboards_.push_back(child_scope);
    for (const auto& [name, value] : e.attributes) {
      if (name == "ID" || name == "name" || (!name.empty() && name.front() == '_')) continue;
      if (const auto key = blackboardKey(value)) {
        child_scope->addRemapping(name, std::string(*key));
      } else {
        child_scope->set(name, value);  // a literal handed to the subtree
      }
    }
    if (const std::string* autoremap = e.attribute("_autoremap")) {
      child_scope->enableAutoRemapping(Convert<bool>::fromString(*autoremap));
    }
    auto n = std::make_unique<SubTreeNode>(std::move(config));
    n->setSubtreeId(id);
    n->setChild(node(t.roots.front(), *child_scope, n->path()));
    return n;
  }

  std::shared_ptr<const ScriptHooks> hooks(const Element& e) {
    std::shared_ptr<ScriptHooks> h;
    for (const auto& [name, value] : e.attributes) {
      const auto hook = hookFromAttribute(name);
      if (!hook) continue;
      auto parsed = script::Script::parse(value);
      if (!h) h = std::make_shared<ScriptHooks>();
      (*h)[*hook].emplace(std::get<script::Script>(std::move(parsed)));
    }
    return h;
  }

  Blackboard::Ptr shared(Blackboard& scope) {
    for (const auto& b : blackboards_) {
      if (b.get() == &scope) return b;
    }
    throw std::logic_error("scope not owned by the tree");
  }

  std::string uniquePath(const std::string& path) {
    if (paths_.insert(path).second) return path;
    for (int i = 2;; ++i) {
      std::string candidate = path + "#" + std::to_string(i);
      if (paths_.insert(candidate).second) return candidate;
    }
  }

  const Document& doc_;
  const NodeRegistry& registry_;
  const Clock& clock_;
  std::vector<Blackboard::Ptr> blackboards_;
  std::set<std::string> paths_;
  int next_uid_ = 1;
};

}  // namespace

Tree build(const Document& doc, const std::string& main_tree, const NodeRegistry& registry,
           const Clock& clock, Blackboard::Ptr blackboard) {
  return Builder(doc, registry, clock).build(main_tree, std::move(blackboard));
}

}  // namespace laserbt::bt::xml
