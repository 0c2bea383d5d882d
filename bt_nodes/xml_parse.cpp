// Reading tree files into xml::Document: tinyxml2 parsing, <include> resolution.

#include <tinyxml2.h>

#include <algorithm>
#include <fstream>
#include <sstream>
#include <system_error>

#include "bt_nodes/xml_document.h"

namespace laserbt::bt::xml {
namespace fs = std::filesystem;
namespace {

Element convert(const tinyxml2::XMLElement& x, int file) {
  Element e;
  e.tag = x.Name();
  e.line = x.GetLineNum();
  e.file = file;
  for (const tinyxml2::XMLAttribute* a = x.FirstAttribute(); a; a = a->Next()) {
    e.attributes.emplace_back(a->Name(), a->Value());
  }
  for (const tinyxml2::XMLElement* c = x.FirstChildElement(); c; c = c->NextSiblingElement()) {
    e.children.push_back(convert(*c, file));
  }
  return e;
}

bool isWithin(const fs::path& file, const fs::path& folder) {
  const auto f = file.lexically_normal();
  const auto d = folder.lexically_normal();
  auto fi = f.begin();
  for (auto di = d.begin(); di != d.end(); ++di, ++fi) {
    if (di->empty()) continue;  // trailing separator
    if (fi == f.end() || *fi != *di) return false;
  }
  return true;
}

fs::path canonicalOrAbsolute(const fs::path& p) {
  std::error_code ec;
  auto c = fs::weakly_canonical(p, ec);
  return ec ? fs::absolute(p) : c;
}

class Parser {
 public:
  Parser(Document& doc, const LoadOptions& options) : doc_(doc), options_(options) {}

  void parseTop(const fs::path& path, const std::string* text) {
    const fs::path base = text ? fs::current_path() : canonicalOrAbsolute(path).parent_path();
    roots_.push_back(base);
    for (const auto& r : options_.include_roots) roots_.push_back(canonicalOrAbsolute(r));
    parseFile(path, text, /*top=*/true, -1, 0);
  }

 private:
  void parseFile(const fs::path& path, const std::string* text, bool top, int from_file,
                 int from_line) {
    const int file = static_cast<int>(doc_.files.size());
    doc_.files.push_back(text ? path.string() : path.lexically_normal().string());
    std::string content;
    if (text) {
      content = *text;
    } else if (!readFile(path, file, from_file, from_line, content)) {
      return;
    }
    if (content.size() > options_.max_file_bytes) {
      doc_.error(file, 1,
                 "file is " + std::to_string(content.size()) + " bytes, larger than the limit of " +
                     std::to_string(options_.max_file_bytes));
      return;
    }
    tinyxml2::XMLDocument xml;
    xml.Parse(content.data(), content.size());
    if (xml.Error()) {
      std::string what = xml.ErrorStr() ? xml.ErrorStr() : "";
      // tinyxml2 repeats the line in its text; the diagnostic carries it already.
      if (const auto pos = what.find(": "); pos != std::string::npos) what = what.substr(pos + 2);
      doc_.error(file, std::max(1, xml.ErrorLineNum()),
                 std::string("malformed XML (") + xml.ErrorName() + ")" +
                     (what.empty() ? "" : ": " + what));
      return;
    }
    const tinyxml2::XMLElement* root = xml.RootElement();
    if (!root) {
      doc_.error(file, 1, "no XML element found (empty file?)");
      return;
    }
    if (std::string_view(root->Name()) != "root") {
      doc_.error(file, root->GetLineNum(),
                 "the top element must be <root>, not <" + std::string(root->Name()) + ">");
      return;
    }
    const char* format = root->Attribute("BTCPP_format");
    if (!format) {
      doc_.warning(file, root->GetLineNum(),
                   "missing BTCPP_format attribute; reading the file as version 4");
    } else if (std::string_view(format) != "4") {
      doc_.error(file, root->GetLineNum(),
                 "BTCPP_format=\"" + std::string(format) +
                     "\" is not supported; this engine reads version 4");
    }
    if (top) {
      if (const char* main = root->Attribute("main_tree_to_execute")) {
        doc_.main_tree_attribute = main;
        doc_.main_line = root->GetLineNum();
      }
    }
    for (const tinyxml2::XMLElement* c = root->FirstChildElement(); c;
         c = c->NextSiblingElement()) {
      const std::string_view tag = c->Name();
      if (tag == "BehaviorTree") {
        addTree(*c, file, path);
      } else if (tag == "include") {
        include(*c, file, path, text != nullptr);
      } else if (tag == "TreeNodesModel") {
        // Editor metadata; the registry is the authority on node types.
      } else {
        doc_.error(file, c->GetLineNum(),
                   "unexpected element <" + std::string(tag) +
                       "> in <root>; expected <BehaviorTree>, <include> or "
                       "<TreeNodesModel>");
      }
    }
  }

  bool readFile(const fs::path& path, int file, int from_file, int from_line,
                std::string& content) {
    std::error_code ec;
    if (fs::is_directory(path, ec)) {
      report(file, from_file, from_line, "'" + path.string() + "' is a folder, not a tree file");
      return false;
    }
    std::ifstream in(path, std::ios::binary);
    if (!in) {
      report(file, from_file, from_line, "cannot open '" + path.string() + "'");
      return false;
    }
    const auto size = fs::file_size(path, ec);
    if (!ec && size > options_.max_file_bytes) {
      doc_.error(file, 1,
                 "file is " + std::to_string(size) + " bytes, larger than the limit of " +
                     std::to_string(options_.max_file_bytes));
      return false;
    }
    std::ostringstream ss;
    ss << in.rdbuf();
    content = ss.str();
    return true;
  }

  // A file that cannot be read is reported where it was asked for.
  void report(int file, int from_file, int from_line, const std::string& message) {
    if (from_file >= 0) {
      doc_.error(from_file, from_line, message);
    } else {
      doc_.error(file, 0, message);
    }
  }

  void addTree(const tinyxml2::XMLElement& x, int file, const fs::path&) {
    const char* id = x.Attribute("ID");
    if (!id || !*id) {
      doc_.error(file, x.GetLineNum(), "<BehaviorTree> needs an ID attribute");
      return;
    }
    if (const TreeDefinition* previous = doc_.findTree(id)) {
      doc_.error(file, x.GetLineNum(),
                 "duplicate BehaviorTree ID '" + std::string(id) + "' (first defined at " +
                     doc_.files[previous->file] + ":" + std::to_string(previous->line) + ")");
      return;
    }
    TreeDefinition t;
    t.id = id;
    t.file = file;
    t.line = x.GetLineNum();
    for (const tinyxml2::XMLElement* c = x.FirstChildElement(); c; c = c->NextSiblingElement()) {
      t.roots.push_back(convert(*c, file));
    }
    doc_.trees.push_back(std::move(t));
  }

  void include(const tinyxml2::XMLElement& x, int file, const fs::path& from, bool from_text) {
    const int line = x.GetLineNum();
    if (x.Attribute("ros_pkg")) {
      doc_.error(file, line,
                 "<include ros_pkg=...> needs ROS; give a path relative to this file instead");
      return;
    }
    const char* rel = x.Attribute("path");
    if (!rel || !*rel) {
      doc_.error(file, line, "<include> needs a path attribute");
      return;
    }
    const fs::path base = from_text ? fs::current_path() : canonicalOrAbsolute(from).parent_path();
    const fs::path target = canonicalOrAbsolute(base / rel);
    const bool allowed = std::any_of(roots_.begin(), roots_.end(),
                                     [&](const fs::path& r) { return isWithin(target, r); });
    if (!allowed) {
      doc_.error(file, line,
                 "include '" + std::string(rel) + "' resolves to '" + target.string() +
                     "', outside the allowed folders");
      return;
    }
    std::error_code ec;
    if (!fs::exists(target, ec)) {
      doc_.error(file, line,
                 "included file '" + std::string(rel) + "' does not exist (looked for '" +
                     target.string() + "')");
      return;
    }
    const fs::path self = from_text ? fs::path() : canonicalOrAbsolute(from);
    if (std::find(stack_.begin(), stack_.end(), target) != stack_.end() || target == self) {
      std::string chain;
      for (const auto& p : stack_) chain += p.filename().string() + " -> ";
      doc_.error(file, line,
                 "include cycle: " + chain + self.filename().string() + " -> " +
                     target.filename().string());
      return;
    }
    if (std::find(done_.begin(), done_.end(), target) != done_.end()) return;  // diamond: read once
    done_.push_back(target);
    if (!from_text) stack_.push_back(self);
    parseFile(target, nullptr, false, file, line);
    if (!from_text) stack_.pop_back();
  }

  Document& doc_;
  const LoadOptions& options_;
  std::vector<fs::path> roots_;
  std::vector<fs::path> stack_;
  std::vector<fs::path> done_;
};

}  // namespace

const std::string* Element::attribute(std::string_view name) const {
  for (const auto& [k, v] : attributes) {
    if (k == name) return &v;
  }
  return nullptr;
}

void Document::error(int file, int line, std::string message) {
  diagnostics.push_back({Diagnostic::Severity::Error, files.at(file), line, std::move(message)});
}

void Document::warning(int file, int line, std::string message) {
  diagnostics.push_back({Diagnostic::Severity::Warning, files.at(file), line, std::move(message)});
}

const TreeDefinition* Document::findTree(std::string_view id) const {
  for (const auto& t : trees) {
    if (t.id == id) return &t;
  }
  return nullptr;
}

Document parse(const fs::path& path, const std::string* text, const LoadOptions& options) {
  Document doc;
  Parser(doc, options).parseTop(path, text);
  return doc;
}

}  // namespace laserbt::bt::xml
