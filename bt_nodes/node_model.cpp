#include "bt_nodes/node_model.h"

#include <tinyxml2.h>

#include "bt_nodes/script_hooks.h"

namespace laserbt::bt {
namespace {

std::string print(tinyxml2::XMLDocument& doc) {
  tinyxml2::XMLPrinter printer;
  doc.Print(&printer);
  return printer.CStr();
}

const char* portElement(PortDirection d) {
  switch (d) {
    case PortDirection::Input:
      return "input_port";
    case PortDirection::Output:
      return "output_port";
    case PortDirection::InOut:
      return "inout_port";
  }
  return "input_port";
}

// XSD simple type that accepts a port's literal or a blackboard reference.
const char* xsdType(const PortInfo& p) {
  if (p.direction == PortDirection::Output) return "blackboardReference";
  if (p.is_script || p.type->is_any) return "xs:string";
  if (p.type->type == typeid(bool)) return "boolOrReference";
  if (p.type->type == typeid(int) || p.type->type == typeid(std::int64_t))
    return "integerOrReference";
  if (p.type->type == typeid(double)) return "decimalOrReference";
  return "xs:string";
}

tinyxml2::XMLElement* add(tinyxml2::XMLNode* parent, const char* name) {
  auto* e = parent->GetDocument()->NewElement(name);
  parent->InsertEndChild(e);
  return e;
}

tinyxml2::XMLElement* attribute(tinyxml2::XMLElement* type, const char* name, const char* xsd_type,
                                bool required) {
  auto* a = add(type, "xs:attribute");
  a->SetAttribute("name", name);
  a->SetAttribute("type", xsd_type);
  if (required) a->SetAttribute("use", "required");
  return a;
}

void commonAttributes(tinyxml2::XMLElement* type) {
  attribute(type, "name", "xs:string", false);
  for (const auto& hook : kHookAttributes)
    attribute(type, std::string(hook).c_str(), "xs:string", false);
}

void children(tinyxml2::XMLElement* type, int min, int max) {
  if (max == 0) return;
  auto* seq = add(type, "xs:sequence");
  auto* g = add(seq, "xs:group");
  g->SetAttribute("ref", "treeNode");
  g->SetAttribute("minOccurs", min);
  if (max < 0) {
    g->SetAttribute("maxOccurs", "unbounded");
  } else {
    g->SetAttribute("maxOccurs", max);
  }
}

void simpleTypes(tinyxml2::XMLElement* schema) {
  auto* ref = add(schema, "xs:simpleType");
  ref->SetAttribute("name", "blackboardReference");
  auto* r = add(ref, "xs:restriction");
  r->SetAttribute("base", "xs:string");
  add(r, "xs:pattern")->SetAttribute("value", "\\{@?[^{}\\s]+\\}");
  for (const auto& [name, base] :
       {std::pair{"boolOrReference", "xs:boolean"}, std::pair{"integerOrReference", "xs:integer"},
        std::pair{"decimalOrReference", "xs:double"}}) {
    auto* t = add(schema, "xs:simpleType");
    t->SetAttribute("name", name);
    auto* u = add(t, "xs:union");
    u->SetAttribute("memberTypes", (std::string(base) + " blackboardReference").c_str());
  }
}

}  // namespace

std::string writeTreeNodesModel(const NodeRegistry& registry) {
  tinyxml2::XMLDocument doc;
  doc.InsertEndChild(doc.NewDeclaration());
  auto* root = add(&doc, "root");
  root->SetAttribute("BTCPP_format", "4");
  auto* model = add(root, "TreeNodesModel");
  for (const NodeManifest* m : registry.manifests()) {
    auto* n = add(model, std::string(toString(m->kind)).c_str());
    n->SetAttribute("ID", m->id.c_str());
    if (!m->description.empty())
      add(n, "MetaFields")
          ->InsertNewChildElement("Metadata")
          ->SetAttribute("description", m->description.c_str());
    for (const auto& p : m->ports) {
      auto* pe = add(n, portElement(p.direction));
      pe->SetAttribute("name", p.name.c_str());
      pe->SetAttribute("type", p.type->name.c_str());
      if (p.default_value) pe->SetAttribute("default", p.default_value->c_str());
      if (!p.description.empty()) pe->SetText(p.description.c_str());
    }
  }
  return print(doc);
}

std::string writeTreeXsd(const NodeRegistry& registry) {
  tinyxml2::XMLDocument doc;
  doc.InsertEndChild(doc.NewDeclaration());
  auto* schema = add(&doc, "xs:schema");
  schema->SetAttribute("xmlns:xs", "http://www.w3.org/2001/XMLSchema");
  schema->SetAttribute("elementFormDefault", "qualified");
  simpleTypes(schema);

  // <root>
  auto* root = add(schema, "xs:element");
  root->SetAttribute("name", "root");
  auto* root_type = add(root, "xs:complexType");
  auto* root_choice = add(root_type, "xs:choice");
  root_choice->SetAttribute("minOccurs", 0);
  root_choice->SetAttribute("maxOccurs", "unbounded");
  auto* inc = add(root_choice, "xs:element");
  inc->SetAttribute("name", "include");
  attribute(add(inc, "xs:complexType"), "path", "xs:string", true);
  auto* bt = add(root_choice, "xs:element");
  bt->SetAttribute("name", "BehaviorTree");
  auto* bt_type = add(bt, "xs:complexType");
  children(bt_type, 1, 1);
  attribute(bt_type, "ID", "xs:string", true);
  auto* tnm = add(root_choice, "xs:element");
  tnm->SetAttribute("name", "TreeNodesModel");
  auto* tnm_seq = add(add(tnm, "xs:complexType"), "xs:sequence");
  auto* any = add(tnm_seq, "xs:any");
  any->SetAttribute("minOccurs", 0);
  any->SetAttribute("maxOccurs", "unbounded");
  any->SetAttribute("processContents", "skip");
  attribute(root_type, "BTCPP_format", "xs:string", false);
  attribute(root_type, "main_tree_to_execute", "xs:string", false);

  // Every node, in compact form, plus the explicit forms and SubTree.
  auto* group = add(schema, "xs:group");
  group->SetAttribute("name", "treeNode");
  auto* choice = add(group, "xs:choice");
  for (const NodeManifest* m : registry.manifests()) {
    auto* e = add(choice, "xs:element");
    e->SetAttribute("name", m->id.c_str());
    if (!m->description.empty())
      add(add(e, "xs:annotation"), "xs:documentation")->SetText(m->description.c_str());
    auto* type = add(e, "xs:complexType");
    children(type, m->min_children, m->max_children);
    commonAttributes(type);
    for (const auto& p : m->ports) attribute(type, p.name.c_str(), xsdType(p), p.required());
  }
  for (const char* tag : {"Action", "Condition", "Control", "Decorator"}) {
    auto* e = add(choice, "xs:element");
    e->SetAttribute("name", tag);
    auto* type = add(e, "xs:complexType");
    const bool leaf = std::string_view(tag) == "Action" || std::string_view(tag) == "Condition";
    if (!leaf)
      children(type, std::string_view(tag) == "Control" ? 1 : 1,
               std::string_view(tag) == "Control" ? -1 : 1);
    attribute(type, "ID", "xs:string", true);
    add(type, "xs:anyAttribute")->SetAttribute("processContents", "skip");
  }
  auto* sub = add(choice, "xs:element");
  sub->SetAttribute("name", "SubTree");
  auto* sub_type = add(sub, "xs:complexType");
  attribute(sub_type, "ID", "xs:string", true);
  add(sub_type, "xs:anyAttribute")->SetAttribute("processContents", "skip");
  return print(doc);
}

}  // namespace laserbt::bt
