// Static checks of a parsed tree document against the node registry: everything that would
// otherwise fail while the robot moves is found here.

#include <algorithm>
#include <functional>
#include <map>
#include <set>

#include "bt_nodes/script/script.h"
#include "bt_nodes/script_hooks.h"
#include "bt_nodes/xml_document.h"

namespace laserbt::bt::xml {
namespace {

constexpr std::string_view kExplicitTags[] = {"Action", "Condition", "Control", "Decorator",
                                              "SubTree"};

std::string join(const std::vector<std::string>& items) {
  std::string out;
  for (const auto& i : items) out += (out.empty() ? "" : ", ") + i;
  return out;
}

// One use of a blackboard key, for the type agreement check.
struct KeyUse {
  std::string tree;  // "" for the root scope ('@' keys)
  std::string key;
  const TypeInfo* type;
  bool is_output;
  int file;
  int line;
  std::string where;  // "Sleep.msec"
};

class Validator {
 public:
  Validator(Document& doc, const NodeRegistry& registry) : doc_(doc), registry_(registry) {}

  std::string run(const LoadOptions& options) {
    for (const auto& t : doc_.trees) {
      tree_ = &t;
      if (t.roots.size() != 1) {
        doc_.error(t.file, t.line,
                   "BehaviorTree '" + t.id + "' must have exactly one root node, it has " +
                       std::to_string(t.roots.size()));
      }
      for (const auto& r : t.roots) element(r, 1);
    }
    checkSubtreeCycles();
    checkKeyTypes();
    return mainTree(options);
  }

 private:
  void element(const Element& e, int depth) {
    const NodeId nid = nodeIdOf(e);
    if (nid.explicit_form && nid.id.empty()) {
      doc_.error(e.file, e.line, "<" + e.tag + "> needs an ID attribute");
      return;
    }
    if (nid.explicit_kind == NodeKind::SubTree || (!nid.explicit_form && e.tag == "SubTree")) {
      subtree(e, nid.id);
      return;
    }
    const NodeManifest* m = registry_.manifest(nid.id);
    if (!m) {
      std::string msg = "unknown node '" + nid.id + "'";
      std::vector<std::string> ids;
      for (const auto* man : registry_.manifests()) ids.push_back(man->id);
      for (const auto& t : doc_.trees) ids.push_back(t.id);
      const std::string hint = nearestName(nid.id, ids);
      if (!hint.empty()) msg += "; did you mean '" + hint + "'?";
      doc_.error(e.file, e.line, msg);
    } else {
      if (nid.explicit_kind && *nid.explicit_kind != m->kind) {
        auto article = [](NodeKind k) { return k == NodeKind::Action ? "an " : "a "; };
        doc_.error(e.file, e.line,
                   "'" + nid.id + "' is " + article(m->kind) + std::string(toString(m->kind)) +
                       ", not " + article(*nid.explicit_kind) +
                       std::string(toString(*nid.explicit_kind)));
      }
      childCount(e, *m);
      ports(e, *m, nid.explicit_form);
      if (m->check) {
        StaticNode view;
        view.children = static_cast<int>(e.children.size());
        view.literal = [&e](std::string_view port) -> const std::string* {
          const std::string* v = e.attribute(port);
          return v && !blackboardKey(*v) ? v : nullptr;
        };
        if (const std::string why = m->check(view); !why.empty())
          doc_.error(e.file, e.line, "'" + m->id + "': " + why);
      }
    }
    for (const auto& c : e.children) element(c, depth + 1);
  }

  void childCount(const Element& e, const NodeManifest& m) {
    const int n = static_cast<int>(e.children.size());
    const bool too_few = n < m.min_children;
    const bool too_many = m.max_children >= 0 && n > m.max_children;
    if (!too_few && !too_many) return;
    std::string expected;
    if (m.max_children == 0) {
      expected = "no children";
    } else if (m.min_children == m.max_children) {
      expected = "exactly " + std::to_string(m.min_children) +
                 (m.min_children == 1 ? " child" : " children");
    } else if (m.max_children < 0) {
      expected = "at least " + std::to_string(m.min_children) +
                 (m.min_children == 1 ? " child" : " children");
    } else {
      expected =
          std::to_string(m.min_children) + " to " + std::to_string(m.max_children) + " children";
    }
    doc_.error(e.file, e.line,
               std::string(toString(m.kind)) + " '" + m.id + "' takes " + expected + ", it has " +
                   std::to_string(n));
  }

  void hookScript(const Element& e, const std::string& attribute, const std::string& code) {
    auto parsed = script::Script::parse(code);
    if (auto* err = std::get_if<script::ParseError>(&parsed)) {
      doc_.error(e.file, e.line,
                 "script in " + attribute + ", column " + std::to_string(err->column) + ": " +
                     err->message);
    }
  }

  void ports(const Element& e, const NodeManifest& m, bool explicit_form) {
    std::set<std::string> given;
    for (const auto& [name, value] : e.attributes) {
      if (name == "name" || (explicit_form && name == "ID")) continue;
      if (hookFromAttribute(name)) {
        hookScript(e, name, value);
        continue;
      }
      const PortInfo* p = m.findPort(name);
      if (!p) {
        std::vector<std::string> names;
        for (const auto& port : m.ports) names.push_back(port.name);
        std::string msg = "'" + m.id + "' has no port '" + name + "'";
        const std::string hint = nearestName(name, names);
        if (!hint.empty()) {
          msg += "; did you mean '" + hint + "'?";
        } else if (names.empty()) {
          msg += " (it has no ports)";
        } else {
          msg += " (ports: " + join(names) + ")";
        }
        doc_.error(e.file, e.line, msg);
        continue;
      }
      given.insert(name);
      portValue(e, m, *p, value);
    }
    for (const auto& p : m.ports) {
      if (given.count(p.name)) continue;
      if (p.required()) {
        doc_.error(e.file, e.line,
                   "'" + m.id + "' needs port '" + p.name + "' (" + p.type->name + ")" +
                       (p.description.empty() ? "" : ": " + p.description));
      } else if (p.default_value) {
        if (const auto key = blackboardKey(*p.default_value)) use(e, m, p, std::string(*key));
      }
    }
  }

  void portValue(const Element& e, const NodeManifest& m, const PortInfo& p,
                 const std::string& value) {
    if (const auto key = blackboardKey(value)) {
      use(e, m, p, std::string(*key));
      return;
    }
    if (p.direction == PortDirection::Output) {
      doc_.error(e.file, e.line,
                 "output port '" + p.name + "' of '" + m.id +
                     "' must name a blackboard key like {" + p.name + "}, not '" + value + "'");
      return;
    }
    if (p.is_script) {
      hookScript(e, "port '" + p.name + "'", value);
      return;
    }
    if (value.find('{') != std::string::npos && value.find('}') != std::string::npos) {
      doc_.error(e.file, e.line,
                 "port '" + p.name + "' of '" + m.id + "': '" + value +
                     "' is not a valid blackboard reference (write {key} with no spaces)");
      return;
    }
    if (p.type->is_any) return;
    try {
      const std::any parsed = p.type->parse(value);
      if (p.check) {
        if (const std::string why = p.check(parsed); !why.empty()) {
          doc_.error(e.file, e.line, "port '" + p.name + "' of '" + m.id + "': " + why);
        }
      }
    } catch (const std::invalid_argument& ex) {
      doc_.error(e.file, e.line, "port '" + p.name + "' of '" + m.id + "': " + ex.what());
    }
  }

  void use(const Element& e, const NodeManifest& m, const PortInfo& p, std::string key) {
    std::string tree = tree_->id;
    if (!key.empty() && key.front() == '@') {
      tree.clear();
      key.erase(0, 1);
    }
    uses_.push_back({tree, key, p.type, p.direction != PortDirection::Input, e.file, e.line,
                     m.id + "." + p.name});
  }

  void subtree(const Element& e, const std::string& id) {
    if (id.empty()) {
      doc_.error(e.file, e.line, "<SubTree> needs an ID attribute");
      return;
    }
    if (!e.children.empty())
      doc_.error(e.file, e.line, "<SubTree ID=\"" + id + "\"> must not have children");
    const TreeDefinition* target = doc_.findTree(id);
    if (!target) {
      std::vector<std::string> ids;
      for (const auto& t : doc_.trees) ids.push_back(t.id);
      std::string msg = "SubTree '" + id + "' does not exist";
      const std::string hint = nearestName(id, ids);
      msg += hint.empty() ? (ids.empty() ? "" : "; trees: " + join(ids))
                          : "; did you mean '" + hint + "'?";
      doc_.error(e.file, e.line, msg);
      return;
    }
    edges_[tree_->id].push_back({id, e.file, e.line});
    SubtreeUse s{tree_->id, id, {}, false};
    for (const auto& [name, value] : e.attributes) {
      if (name == "ID" || name == "name") continue;
      if (name == "_autoremap") {
        try {
          s.autoremap = Convert<bool>::fromString(value);
        } catch (const std::invalid_argument& ex) {
          doc_.error(e.file, e.line, std::string("_autoremap: ") + ex.what());
        }
        continue;
      }
      if (hookFromAttribute(name)) {
        hookScript(e, name, value);
        continue;
      }
      if (!name.empty() && name.front() == '_') {
        doc_.error(e.file, e.line, "unknown attribute '" + name + "' on SubTree");
        continue;
      }
      if (const auto key = blackboardKey(value)) s.remap.emplace_back(name, std::string(*key));
    }
    subtree_uses_.push_back(std::move(s));
  }

  void checkSubtreeCycles() {
    std::set<std::string> reported;
    for (const auto& t : doc_.trees) {
      std::vector<std::string> stack;
      findCycle(t.id, stack, reported);
    }
  }

  void findCycle(const std::string& id, std::vector<std::string>& stack,
                 std::set<std::string>& reported) {
    if (stack.size() > doc_.trees.size()) return;
    stack.push_back(id);
    for (const auto& edge : edges_[id]) {
      if (edge.to == stack.front()) {
        std::string chain;
        for (const auto& s : stack) chain += s + " -> ";
        std::vector<std::string> members = stack;
        std::sort(members.begin(), members.end());
        std::string cycle_key;
        for (const auto& m : members) cycle_key += m + "\n";
        if (reported.insert(cycle_key).second) {
          doc_.error(
              edge.file, edge.line,
              "tree '" + stack.front() + "' contains itself through SubTree: " + chain + edge.to);
        }
      } else if (std::find(stack.begin(), stack.end(), edge.to) == stack.end()) {
        findCycle(edge.to, stack, reported);
      }
    }
    stack.pop_back();
  }

  // Keys are nodes of a union-find; SubTree remapping joins a subtree's key with its parent's.
  void checkKeyTypes() {
    std::map<std::pair<std::string, std::string>, std::pair<std::string, std::string>> parent;
    std::function<std::pair<std::string, std::string>(std::pair<std::string, std::string>)> find =
        [&](std::pair<std::string, std::string> k) {
          auto it = parent.find(k);
          if (it == parent.end() || it->second == k) return k;
          auto r = find(it->second);
          parent[k] = r;
          return r;
        };
    auto unite = [&](const std::pair<std::string, std::string>& a,
                     const std::pair<std::string, std::string>& b) {
      const auto ra = find(a), rb = find(b);
      if (ra != rb) parent[ra] = rb;
    };
    // Keys each tree uses, directly or (with _autoremap) through its subtrees.
    std::map<std::string, std::set<std::string>> keys;
    for (const auto& u : uses_) keys[u.tree].insert(u.key);
    for (std::size_t round = 0; round <= doc_.trees.size(); ++round) {
      bool changed = false;
      for (const auto& s : subtree_uses_) {
        for (const auto& [inner, outer] : s.remap) changed |= keys[s.parent].insert(outer).second;
        if (!s.autoremap) continue;
        for (const auto& k : keys[s.child]) changed |= keys[s.parent].insert(k).second;
      }
      if (!changed) break;
    }
    for (const auto& s : subtree_uses_) {
      std::set<std::string> remapped;
      for (const auto& [inner, outer] : s.remap) {
        remapped.insert(inner);
        unite({s.child, inner}, outer.front() == '@'
                                    ? std::pair<std::string, std::string>{"", outer.substr(1)}
                                    : std::pair<std::string, std::string>{s.parent, outer});
      }
      if (s.autoremap) {
        for (const auto& k : keys[s.child]) {
          if (!remapped.count(k)) unite({s.child, k}, {s.parent, k});
        }
      }
    }
    if (const std::string main = mainTreeQuiet(); !main.empty()) {
      for (const auto& k : keys[""]) unite({"", k}, {main, k});
    }
    std::map<std::pair<std::string, std::string>, const KeyUse*> first;
    for (const auto& u : uses_) {
      if (u.type->is_any) continue;
      if (!u.is_output && u.type->type == typeid(std::string)) continue;  // text reads anything
      const auto root = find({u.tree, u.key});
      auto [it, inserted] = first.emplace(root, &u);
      if (inserted || it->second->type->type == u.type->type) continue;
      const KeyUse& f = *it->second;
      doc_.error(u.file, u.line,
                 "blackboard key '" + u.key + "' is used as " + u.type->name + " by " + u.where +
                     " but as " + f.type->name + " by " + f.where + " at " + doc_.files[f.file] +
                     ":" + std::to_string(f.line));
    }
  }

  std::string mainTreeQuiet() const {
    if (!doc_.main_tree_attribute.empty()) return doc_.main_tree_attribute;
    return doc_.trees.size() == 1 ? doc_.trees.front().id : std::string();
  }

  std::string mainTree(const LoadOptions& options) {
    std::vector<std::string> ids;
    for (const auto& t : doc_.trees) ids.push_back(t.id);
    const bool chosen_by_option = !options.main_tree.empty();
    const std::string wanted = chosen_by_option ? options.main_tree : doc_.main_tree_attribute;
    if (!wanted.empty()) {
      if (doc_.findTree(wanted)) return wanted;
      if (!doc_.files.empty()) {
        doc_.error(0, chosen_by_option ? 0 : doc_.main_line,
                   "main tree '" + wanted + "' does not exist" +
                       (ids.empty() ? "" : "; trees: " + join(ids)));
      }
      return {};
    }
    if (doc_.trees.size() == 1) return doc_.trees.front().id;
    if (doc_.trees.empty()) {
      if (!doc_.files.empty() && !hasErrors()) doc_.error(0, 1, "no <BehaviorTree> found");
      return {};
    }
    doc_.error(0, 1,
               "several trees (" + join(ids) +
                   ") and no main_tree_to_execute: say which one runs (or pass --tree)");
    return {};
  }

  bool hasErrors() const {
    return std::any_of(doc_.diagnostics.begin(), doc_.diagnostics.end(), [](const Diagnostic& d) {
      return d.severity == Diagnostic::Severity::Error;
    });
  }

  struct Edge {
    std::string to;
    int file;
    int line;
  };
  struct SubtreeUse {
    std::string parent;
    std::string child;
    std::vector<std::pair<std::string, std::string>> remap;  // inner, outer
    bool autoremap;
  };

  Document& doc_;
  const NodeRegistry& registry_;
  const TreeDefinition* tree_ = nullptr;
  std::vector<KeyUse> uses_;
  std::map<std::string, std::vector<Edge>> edges_;
  std::vector<SubtreeUse> subtree_uses_;
};

}  // namespace

NodeId nodeIdOf(const Element& e) {
  NodeId n;
  for (std::size_t i = 0; i < std::size(kExplicitTags); ++i) {
    if (e.tag == kExplicitTags[i]) {
      n.explicit_form = e.tag != "SubTree";
      n.explicit_kind = static_cast<NodeKind>(i);
      const std::string* id = e.attribute("ID");
      n.id = id ? *id : std::string();
      return n;
    }
  }
  n.id = e.tag;
  return n;
}

std::string validate(Document& doc, const NodeRegistry& registry, const LoadOptions& options) {
  return Validator(doc, registry).run(options);
}

}  // namespace laserbt::bt::xml
