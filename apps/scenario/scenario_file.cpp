#include "apps/scenario/scenario_file.h"

#include <tinyxml2.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "drivers/sim/world/world_file.h"
#include "perception/keyboard_layout.h"

namespace laserbt::apps::scenario {
namespace {

namespace fs = std::filesystem;
namespace world = drivers::sim::world;
using Type = ScenarioStep::Type;

struct ElementSpec {
  const char* name;
  Type type;
  std::vector<const char*> attributes;
};

const std::vector<ElementSpec>& elementSpecs() {
  static const std::vector<ElementSpec> specs = {
      {"point", Type::kPoint, {"object", "button", "point", "offset", "for"}},
      {"look_away", Type::kLookAway, {"for"}},
      {"off_table", Type::kOffTable, {"for"}},
      {"wait", Type::kWait, {"for"}},
      {"freeze_camera", Type::kFreezeCamera, {}},
      {"unfreeze_camera", Type::kUnfreezeCamera, {}},
      {"daemon", Type::kDaemon, {"command"}},
      {"mark", Type::kMark, {"name"}},
      {"expect_near",
       Type::kExpectNear,
       {"object", "point", "offset", "tolerance", "within", "axes", "settled", "since", "measure"}},
      {"expect_gripper", Type::kExpectGripper, {"state", "object", "max_opening", "within"}},
      {"expect_inside", Type::kExpectInside, {"object", "container", "within"}},
      {"expect_still", Type::kExpectStill, {"for", "settle", "tolerance", "angle_tolerance"}},
      {"expect_moved", Type::kExpectMoved, {"since", "direction", "min", "max", "within"}},
      {"expect_turned", Type::kExpectTurned, {"since", "object", "min", "max", "within"}},
      {"expect_ran", Type::kExpectRan, {"node"}},
      {"expect_never_ran", Type::kExpectNeverRan, {"node"}},
      {"expect_error", Type::kExpectError, {"kind", "contains", "within"}},
      {"expect_no_error", Type::kExpectNoError, {"kind"}},
      {"expect_mode", Type::kExpectMode, {"mode", "within"}},
      {"expect_spot", Type::kExpectSpot, {"visible", "within"}},
  };
  return specs;
}

const char* const kRootAttributes[] = {"name",   "tree", "main_tree", "world",
                                       "layout", "seed", "timeout"};

std::string fmt(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

std::string joinNames(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

/// Collects the issues of one file and reads typed attributes.
class Parser {
 public:
  Parser(std::string file, fs::path base_dir)
      : file_(std::move(file)), base_(std::move(base_dir)) {}

  void issue(int line, const std::string& message) { issues_.push_back({file_, line, message}); }
  std::vector<ScenarioIssue>& issues() { return issues_; }

  const char* text(const tinyxml2::XMLElement& e, const char* name) { return e.Attribute(name); }

  std::optional<double> number(const tinyxml2::XMLElement& e, const char* name) {
    const char* t = e.Attribute(name);
    if (!t) return std::nullopt;
    char* end = nullptr;
    errno = 0;
    const double v = std::strtod(t, &end);
    if (end == t || *end != '\0' || errno == ERANGE || !std::isfinite(v)) {
      issue(e.GetLineNum(), std::string("attribute '") + name + "' of <" + e.Name() +
                                "> is not a number: '" + t + "'");
      return std::nullopt;
    }
    return v;
  }

  /// A number >= 0 (or > 0 when `positive`).
  std::optional<double> duration(const tinyxml2::XMLElement& e, const char* name,
                                 bool positive = false) {
    auto v = number(e, name);
    if (v && (*v < 0 || (positive && *v == 0))) {
      issue(e.GetLineNum(), std::string("attribute '") + name + "' of <" + e.Name() + "> must be " +
                                (positive ? "> 0" : ">= 0") + " (seconds or metres), got " +
                                fmt(*v));
      return std::nullopt;
    }
    return v;
  }

  std::optional<Eigen::Vector3d> vector3(const tinyxml2::XMLElement& e, const char* name) {
    const char* t = e.Attribute(name);
    if (!t) return std::nullopt;
    std::string s(t);
    for (char& c : s) {
      if (c == ';' || c == ',') c = ' ';
    }
    std::istringstream in(s);
    Eigen::Vector3d v;
    std::string extra;
    if (!(in >> v.x() >> v.y() >> v.z()) || (in >> extra) || !v.allFinite()) {
      issue(e.GetLineNum(), std::string("attribute '") + name + "' of <" + e.Name() +
                                "> must be three numbers 'x y z', got '" + t + "'");
      return std::nullopt;
    }
    return v;
  }

  std::optional<bool> boolean(const tinyxml2::XMLElement& e, const char* name) {
    const char* t = e.Attribute(name);
    if (!t) return std::nullopt;
    const std::string s(t);
    if (s == "true" || s == "1") return true;
    if (s == "false" || s == "0") return false;
    issue(e.GetLineNum(), std::string("attribute '") + name + "' of <" + e.Name() +
                              "> must be true or false, got '" + t + "'");
    return std::nullopt;
  }

  /// One of `choices`; issues an error otherwise.
  std::string choice(const tinyxml2::XMLElement& e, const char* name,
                     const std::vector<std::string>& choices, bool required) {
    const char* t = e.Attribute(name);
    if (!t) {
      if (required) {
        issue(e.GetLineNum(), std::string("<") + e.Name() + "> needs the attribute '" + name +
                                  "' (" + joinNames(choices) + ")");
      }
      return {};
    }
    for (const auto& c : choices) {
      if (c == t) return c;
    }
    issue(e.GetLineNum(), std::string("attribute '") + name + "' of <" + e.Name() + "> is '" + t +
                              "'; expected one of: " + joinNames(choices));
    return {};
  }

  void checkAttributes(const tinyxml2::XMLElement& e, const std::vector<const char*>& allowed) {
    for (const tinyxml2::XMLAttribute* a = e.FirstAttribute(); a; a = a->Next()) {
      bool known = false;
      for (const char* n : allowed) known = known || std::string(n) == a->Name();
      if (!known) {
        std::vector<std::string> names(allowed.begin(), allowed.end());
        issue(e.GetLineNum(),
              std::string("unknown attribute '") + a->Name() + "' on <" + e.Name() + ">" +
                  (names.empty() ? " (it takes none)" : "; allowed: " + joinNames(names)));
      }
    }
  }

  fs::path resolve(const std::string& p) const {
    fs::path path(p);
    if (path.is_relative()) path = base_ / path;
    return path.lexically_normal();
  }

  const std::string& file() const { return file_; }

 private:
  std::string file_;
  fs::path base_;
  std::vector<ScenarioIssue> issues_;
};

struct Context {
  std::optional<world::WorldDescription> world;
  std::optional<perception::KeyboardLayout> layout;
  std::set<std::string> marks;
};

void checkObject(Parser& p, const Context& c, int line, const std::string& name, const char* what) {
  if (!c.world || c.world->find(name)) return;
  std::vector<std::string> names;
  for (const auto& o : c.world->objects) names.push_back(o.name);
  p.issue(line, std::string(what) + " '" + name + "' is not in the world '" + c.world->name +
                    "'; its objects: " + joinNames(names));
}

void checkButton(Parser& p, const Context& c, int line, const std::string& name) {
  if (!c.layout || c.layout->find(name)) return;
  std::vector<std::string> names;
  for (const auto& b : c.layout->buttons) names.push_back(b.name);
  p.issue(line, "button '" + name + "' is not on the keyboard '" + c.layout->name +
                    "'; its buttons: " + joinNames(names));
}

void checkMark(Parser& p, const Context& c, const tinyxml2::XMLElement& e, std::string& out,
               bool required) {
  const char* since = e.Attribute("since");
  if (!since) {
    if (required) {
      p.issue(e.GetLineNum(),
              std::string("<") + e.Name() + "> needs the attribute 'since' (a <mark> set earlier)");
    }
    return;
  }
  out = since;
  if (!c.marks.count(out)) {
    p.issue(e.GetLineNum(), std::string("<") + e.Name() + "> uses the mark '" + out +
                                "', which no earlier <mark name=\"" + out + "\"/> sets");
  }
}

/// Reads object= / button= / point= (exactly one of the allowed ones) and offset=.
std::optional<TargetRef> readTarget(Parser& p, const Context& c, const tinyxml2::XMLElement& e,
                                    bool allow_button) {
  TargetRef t;
  int given = 0;
  if (const char* o = e.Attribute("object")) {
    ++given;
    t.kind = TargetRef::Kind::kObject;
    t.name = o;
    checkObject(p, c, e.GetLineNum(), t.name, "object");
  }
  if (allow_button) {
    if (const char* b = e.Attribute("button")) {
      ++given;
      t.kind = TargetRef::Kind::kButton;
      t.name = b;
      checkButton(p, c, e.GetLineNum(), t.name);
    }
  }
  if (e.Attribute("point")) {
    ++given;
    t.kind = TargetRef::Kind::kPoint;
    if (auto v = p.vector3(e, "point")) t.point = *v;
  }
  const std::string options =
      allow_button ? "'object', 'button' or 'point'" : "'object' or 'point'";
  if (given != 1) {
    p.issue(e.GetLineNum(), std::string("<") + e.Name() + "> needs exactly one of " + options +
                                (given == 0 ? "" : " (several given)"));
    return std::nullopt;
  }
  if (auto off = p.vector3(e, "offset")) t.offset = *off;
  return t;
}

void readStep(Parser& p, Context& c, const tinyxml2::XMLElement& e, const ElementSpec& spec,
              Scenario& out) {
  p.checkAttributes(e, spec.attributes);
  if (!e.NoChildren() && e.FirstChildElement()) {
    p.issue(e.GetLineNum(), std::string("<") + e.Name() + "> takes no child elements");
  }
  ScenarioStep s;
  s.type = spec.type;
  s.line = e.GetLineNum();
  const int line = s.line;
  auto within = [&] {
    if (auto v = p.duration(e, "within")) s.within_s = *v;
  };
  switch (spec.type) {
    case Type::kPoint:
      if (auto t = readTarget(p, c, e, true)) s.target = *t;
      if (auto v = p.duration(e, "for")) s.duration_s = *v;
      break;
    case Type::kLookAway:
    case Type::kOffTable:
      if (auto v = p.duration(e, "for")) s.duration_s = *v;
      break;
    case Type::kWait:
      if (!e.Attribute("for")) p.issue(line, "<wait> needs the attribute 'for' (seconds)");
      if (auto v = p.duration(e, "for")) s.duration_s = *v;
      break;
    case Type::kFreezeCamera:
    case Type::kUnfreezeCamera:
      break;
    case Type::kDaemon:
      s.command = p.choice(e, "command", {"start", "stop", "halt", "reset"}, true);
      break;
    case Type::kMark:
      if (const char* n = e.Attribute("name"); n && *n) {
        s.name = n;
        c.marks.insert(s.name);
      } else {
        p.issue(line, "<mark> needs a non-empty attribute 'name'");
      }
      break;
    case Type::kExpectNear:
      if (auto t = readTarget(p, c, e, false)) s.target = *t;
      if (auto v = p.duration(e, "tolerance", true)) s.tolerance_m = *v;
      within();
      s.planar = p.choice(e, "axes", {"xyz", "xy"}, false) == "xy";
      if (auto b = p.boolean(e, "settled")) s.settled = *b;
      checkMark(p, c, e, s.since, false);
      if (const char* m = e.Attribute("measure")) s.name = m;
      break;
    case Type::kExpectGripper:
      s.state = p.choice(e, "state", {"open", "closed", "holding"}, true);
      if (const char* o = e.Attribute("object")) {
        s.object = o;
        checkObject(p, c, line, s.object, "object");
        if (!s.state.empty() && s.state != "holding") {
          p.issue(line, "attribute 'object' of <expect_gripper> needs state=\"holding\"");
        }
      }
      if (auto v = p.duration(e, "max_opening", true)) s.max_opening = *v;
      within();
      break;
    case Type::kExpectInside:
      if (const char* o = e.Attribute("object")) {
        s.object = o;
        checkObject(p, c, line, s.object, "object");
      } else {
        p.issue(line, "<expect_inside> needs the attribute 'object'");
      }
      if (const char* o = e.Attribute("container")) {
        s.container = o;
        checkObject(p, c, line, s.container, "container");
      } else {
        p.issue(line, "<expect_inside> needs the attribute 'container'");
      }
      within();
      break;
    case Type::kExpectStill:
      if (!e.Attribute("for")) p.issue(line, "<expect_still> needs the attribute 'for' (seconds)");
      if (auto v = p.duration(e, "for", true)) s.duration_s = *v;
      if (auto v = p.duration(e, "settle")) s.settle_s = *v;
      s.tolerance_m = 0.002;
      if (auto v = p.duration(e, "tolerance", true)) s.tolerance_m = *v;
      if (auto v = p.duration(e, "angle_tolerance", true)) s.angle_tolerance_rad = *v;
      if (s.settle_s >= s.duration_s && s.duration_s > 0) {
        p.issue(line, "<expect_still> settle (" + fmt(s.settle_s) +
                          " s) must be shorter than for (" + fmt(s.duration_s) + " s)");
      }
      break;
    case Type::kExpectMoved:
    case Type::kExpectTurned:
      checkMark(p, c, e, s.since, true);
      if (spec.type == Type::kExpectMoved) {
        if (auto d = p.vector3(e, "direction")) {
          if (d->norm() < 1e-9) {
            p.issue(line, "attribute 'direction' of <expect_moved> must not be zero");
          } else {
            s.direction = d->normalized();
          }
        } else if (!e.Attribute("direction")) {
          p.issue(line, "<expect_moved> needs the attribute 'direction' (x y z, base_link)");
        }
      }
      if (spec.type == Type::kExpectTurned) {
        if (const char* o = e.Attribute("object")) {
          s.object = o;
          checkObject(p, c, line, s.object, "object");
        }
      }
      s.min = p.number(e, "min");
      s.max = p.number(e, "max");
      if (!s.min && !s.max && !e.Attribute("min") && !e.Attribute("max")) {
        p.issue(line, std::string("<") + e.Name() + "> needs 'min', 'max' or both");
      }
      if (s.min && s.max && *s.min > *s.max) {
        p.issue(line, std::string("<") + e.Name() + "> min (" + fmt(*s.min) + ") is above max (" +
                          fmt(*s.max) + ")");
      }
      within();
      break;
    case Type::kExpectRan:
    case Type::kExpectNeverRan:
      if (const char* n = e.Attribute("node"); n && *n) {
        s.node = n;
      } else {
        p.issue(line, std::string("<") + e.Name() +
                          "> needs a non-empty attribute 'node' (a path, name or node ID)");
      }
      break;
    case Type::kExpectError:
      if (const char* k = e.Attribute("kind")) s.kind = k;
      if (const char* t = e.Attribute("contains")) s.contains = t;
      within();
      break;
    case Type::kExpectNoError:
      if (const char* k = e.Attribute("kind")) s.kind = k;
      break;
    case Type::kExpectMode:
      s.state = p.choice(e, "mode", {"idle", "running", "faulted", "estopped"}, true);
      within();
      break;
    case Type::kExpectSpot:
      if (auto b = p.boolean(e, "visible")) s.visible = *b;
      within();
      break;
  }
  out.steps.push_back(std::move(s));
}

void loadReferences(Parser& p, Context& c, const tinyxml2::XMLElement& root, Scenario& s) {
  const int line = root.GetLineNum();
  if (const char* t = root.Attribute("tree"); t && *t) {
    s.tree = p.resolve(t);
    if (!fs::is_regular_file(s.tree)) {
      p.issue(line, "tree file '" + s.tree.string() + "' does not exist");
    }
  } else {
    p.issue(line, "<scenario> needs the attribute 'tree' (a tree file, relative to this file)");
  }
  if (const char* m = root.Attribute("main_tree")) s.main_tree = m;
  if (const char* w = root.Attribute("world"); w && *w) s.world = p.resolve(w);
  const fs::path world_file =
      s.world.empty() ? fs::path(LASERBT_SCENARIO_TREES_DIR) / "worlds/reference_world.xml"
                      : s.world;
  try {
    c.world = world::loadWorldFile(world_file.string());
  } catch (const world::WorldFileError& e) {
    p.issues().push_back({e.file(), e.line(), e.what()});
    // what() already is "FILE:LINE: error: message"; keep only the message part.
    const std::string w = e.what();
    const auto at = w.find(": error: ");
    p.issues().back().message = at == std::string::npos ? w : w.substr(at + 9);
  }
  if (const char* l = root.Attribute("layout"); l && *l) {
    s.layout = p.resolve(l);
  } else if (c.world && !c.world->keyboard.layout_path.empty()) {
    s.layout = c.world->keyboard.layout_path;
  }
  const fs::path layout_file =
      s.layout.empty() ? fs::path(LASERBT_SCENARIO_TREES_DIR) / "keyboards/paper_keyboard.xml"
                       : s.layout;
  try {
    c.layout = perception::loadKeyboardLayout(layout_file.string());
  } catch (const perception::LayoutError& e) {
    const std::string w = e.what();
    const auto at = w.find(": error: ");
    p.issues().push_back({e.file(), e.line(), at == std::string::npos ? w : w.substr(at + 9)});
  }
}

Scenario parseDocument(Parser& p, const tinyxml2::XMLDocument& doc) {
  Scenario s;
  const tinyxml2::XMLElement* root = doc.RootElement();
  if (!root || std::string(root->Name()) != "scenario") {
    p.issue(root ? root->GetLineNum() : 1,
            std::string("the root element must be <scenario>, found <") +
                (root ? root->Name() : "") + ">");
    return s;
  }
  p.checkAttributes(*root, {std::begin(kRootAttributes), std::end(kRootAttributes)});
  if (const char* n = root->Attribute("name"); n && *n) {
    s.name = n;
  } else {
    p.issue(root->GetLineNum(), "<scenario> needs a non-empty attribute 'name'");
  }
  if (const char* t = root->Attribute("seed")) {
    char* end = nullptr;
    errno = 0;
    const unsigned long long v = std::strtoull(t, &end, 10);
    if (end == t || *end != '\0' || errno == ERANGE || *t == '-') {
      p.issue(root->GetLineNum(),
              std::string("attribute 'seed' of <scenario> must be a non-negative integer, got '") +
                  t + "'");
    } else {
      s.seed = v;
    }
  }
  if (auto v = p.duration(*root, "timeout", true)) s.timeout_s = *v;
  Context c;
  loadReferences(p, c, *root, s);
  bool first = true;
  for (const tinyxml2::XMLElement* e = root->FirstChildElement(); e; e = e->NextSiblingElement()) {
    const std::string name = e->Name();
    if (name == "description") {
      if (!first) p.issue(e->GetLineNum(), "<description> must be the first element");
      if (e->GetText()) s.description = e->GetText();
      first = false;
      continue;
    }
    first = false;
    const ElementSpec* spec = nullptr;
    for (const auto& es : elementSpecs()) {
      if (name == es.name) spec = &es;
    }
    if (!spec) {
      std::vector<std::string> names;
      for (const auto& es : elementSpecs()) names.push_back(es.name);
      p.issue(e->GetLineNum(),
              "unknown element <" + name + ">; expected one of: description, " + joinNames(names));
      continue;
    }
    readStep(p, c, *e, *spec, s);
  }
  if (s.steps.empty()) p.issue(root->GetLineNum(), "<scenario> has no steps");
  return s;
}

Scenario parseOrIssues(const std::string& xml, const std::string& file_name,
                       const fs::path& base_dir, std::vector<ScenarioIssue>& issues) {
  Parser p(file_name, base_dir);
  tinyxml2::XMLDocument doc;
  Scenario s;
  if (doc.Parse(xml.data(), xml.size()) != tinyxml2::XML_SUCCESS) {
    p.issue(doc.ErrorLineNum(), std::string("malformed XML: ") + doc.ErrorStr());
  } else {
    s = parseDocument(p, doc);
  }
  issues = std::move(p.issues());
  return s;
}

bool readFile(const fs::path& file, std::string& out) {
  std::ifstream in(file, std::ios::binary);
  if (!in) return false;
  std::ostringstream ss;
  ss << in.rdbuf();
  out = ss.str();
  return true;
}

}  // namespace

std::string ScenarioIssue::toString() const {
  return file + ":" + std::to_string(line) + ": error: " + message;
}

namespace {
std::string joinIssues(const std::vector<ScenarioIssue>& issues) {
  std::string out;
  for (const auto& i : issues) out += (out.empty() ? "" : "\n") + i.toString();
  return out;
}
}  // namespace

ScenarioFileError::ScenarioFileError(std::vector<ScenarioIssue> issues)
    : std::runtime_error(joinIssues(issues)), issues_(std::move(issues)) {}

std::string TargetRef::describe() const {
  std::string base;
  switch (kind) {
    case Kind::kObject:
      base = name;
      break;
    case Kind::kButton:
      base = "button " + name;
      break;
    case Kind::kPoint:
      base = "(" + fmt(point.x()) + ", " + fmt(point.y()) + ", " + fmt(point.z()) + ")";
      break;
  }
  if (!offset.isZero()) {
    base += " + (" + fmt(offset.x()) + ", " + fmt(offset.y()) + ", " + fmt(offset.z()) + ")";
  }
  return base;
}

const char* elementName(ScenarioStep::Type type) {
  for (const auto& es : elementSpecs()) {
    if (es.type == type) return es.name;
  }
  return "?";
}

std::string ScenarioStep::describe() const {
  const std::string for_text = duration_s > 0 ? " for " + fmt(duration_s) + " s" : "";
  const std::string within_text = within_s > 0 ? " within " + fmt(within_s) + " s" : "";
  std::string range;
  if (min) range += " >= " + fmt(*min);
  if (max) range += (min ? " and <= " : " <= ") + fmt(*max);
  switch (type) {
    case Type::kPoint:
      return "point at " + target.describe() + for_text;
    case Type::kLookAway:
      return "look away" + for_text;
    case Type::kOffTable:
      return "point off the table" + for_text;
    case Type::kWait:
      return "wait" + for_text;
    case Type::kFreezeCamera:
      return "freeze the camera";
    case Type::kUnfreezeCamera:
      return "unfreeze the camera";
    case Type::kDaemon:
      return "daemon " + command;
    case Type::kMark:
      return "mark '" + name + "'";
    case Type::kExpectNear:
      return "expect tool within " + fmt(tolerance_m) + " m" + (planar ? " (xy)" : "") + " of " +
             target.describe() + (settled ? " at rest" : "") + within_text;
    case Type::kExpectGripper:
      return "expect gripper " + state + (object.empty() ? "" : " " + object) +
             (max_opening ? " at most " + fmt(*max_opening) + " m open" : "") + within_text;
    case Type::kExpectInside:
      return "expect " + object + " inside " + container + within_text;
    case Type::kExpectStill:
      return "expect no motion" + for_text +
             (settle_s > 0 ? " (after " + fmt(settle_s) + " s to stop)" : "");
    case Type::kExpectMoved:
      return "expect tool moved along (" + fmt(direction.x()) + ", " + fmt(direction.y()) + ", " +
             fmt(direction.z()) + ") since '" + since + "'" + range + " m" + within_text;
    case Type::kExpectTurned:
      return "expect " +
             (object.empty() ? std::string("tool turned in yaw") : object + " turned about z") +
             " since '" + since + "'" + range + " rad" + within_text;
    case Type::kExpectRan:
      return "expect node " + node + " ran";
    case Type::kExpectNeverRan:
      return "expect node " + node + " never ran";
    case Type::kExpectError:
      return "expect error" + (kind.empty() ? "" : " of kind " + kind) +
             (contains.empty() ? "" : " containing '" + contains + "'") + within_text;
    case Type::kExpectNoError:
      return "expect no error" + (kind.empty() ? "" : " of kind " + kind);
    case Type::kExpectMode:
      return "expect daemon " + state + within_text;
    case Type::kExpectSpot:
      return std::string(visible ? "expect the camera to see the spot" : "expect no spot seen") +
             within_text;
  }
  return "?";
}

Scenario parseScenario(const std::string& xml, const std::string& file_name,
                       const fs::path& base_dir) {
  std::vector<ScenarioIssue> issues;
  Scenario s = parseOrIssues(xml, file_name, base_dir, issues);
  if (!issues.empty()) throw ScenarioFileError(std::move(issues));
  return s;
}

std::vector<ScenarioIssue> validateScenarioFile(const fs::path& file) {
  std::string xml;
  if (!readFile(file, xml)) return {{file.string(), 0, "cannot read the file"}};
  std::vector<ScenarioIssue> issues;
  parseOrIssues(xml, file.string(), fs::absolute(file).parent_path(), issues);
  return issues;
}

Scenario loadScenarioFile(const fs::path& file) {
  std::string xml;
  if (!readFile(file, xml)) throw ScenarioFileError({{file.string(), 0, "cannot read the file"}});
  Scenario s = parseScenario(xml, file.string(), fs::absolute(file).parent_path());
  s.file = fs::absolute(file).lexically_normal();
  return s;
}

}  // namespace laserbt::apps::scenario

namespace laserbt::apps::scenario {

RootElement rootElementOf(const std::filesystem::path& file) {
  std::string xml;
  if (!readFile(file, xml)) return {};
  tinyxml2::XMLDocument doc;
  if (doc.Parse(xml.data(), xml.size()) != tinyxml2::XML_SUCCESS || !doc.RootElement()) return {};
  return {doc.RootElement()->Name(), doc.RootElement()->GetLineNum()};
}

}  // namespace laserbt::apps::scenario
