#include "drivers/sim/world/world_file.h"

#include <tinyxml2.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <map>
#include <set>
#include <sstream>

namespace laserbt::drivers::sim::world {
namespace {

namespace fs = std::filesystem;
using tinyxml2::XMLElement;

// Everything one parse needs to name errors.
struct Ctx {
  std::string file;
  std::string base_dir;

  [[noreturn]] void fail(const XMLElement* el, const std::string& message) const {
    throw WorldFileError(file, el != nullptr ? el->GetLineNum() : 0, message);
  }
};

std::string tag(const XMLElement* el) { return std::string("<") + el->Name() + ">"; }

void checkAttributes(const Ctx& ctx, const XMLElement* el,
                     std::initializer_list<const char*> allowed) {
  for (const tinyxml2::XMLAttribute* a = el->FirstAttribute(); a != nullptr; a = a->Next()) {
    bool known = false;
    for (const char* name : allowed) known = known || std::string(name) == a->Name();
    if (!known) ctx.fail(el, "unknown attribute '" + std::string(a->Name()) + "' on " + tag(el));
  }
}

double parseNumber(const Ctx& ctx, const XMLElement* el, const char* name, const char* text) {
  std::istringstream in(text);
  double value = 0.0;
  in >> value;
  if (in.fail() || !(in >> std::ws).eof() || !std::isfinite(value)) {
    ctx.fail(el, "attribute '" + std::string(name) + "' of " + tag(el) +
                     " is not a finite number: '" + text + "'");
  }
  return value;
}

double number(const Ctx& ctx, const XMLElement* el, const char* name, double fallback) {
  const char* text = el->Attribute(name);
  return text == nullptr ? fallback : parseNumber(ctx, el, name, text);
}

double requiredNumber(const Ctx& ctx, const XMLElement* el, const char* name) {
  const char* text = el->Attribute(name);
  if (text == nullptr) ctx.fail(el, tag(el) + " needs attribute '" + name + "'");
  return parseNumber(ctx, el, name, text);
}

double positive(const Ctx& ctx, const XMLElement* el, const char* name, double value) {
  if (!(value > 0.0)) {
    std::ostringstream m;
    m << "attribute '" << name << "' of " << tag(el) << " must be > 0, got " << value;
    ctx.fail(el, m.str());
  }
  return value;
}

std::vector<double> numberList(const Ctx& ctx, const XMLElement* el, const char* name) {
  std::vector<double> out;
  const char* text = el->Attribute(name);
  if (text == nullptr) return out;
  std::istringstream in(text);
  std::string word;
  while (in >> word) out.push_back(parseNumber(ctx, el, name, word.c_str()));
  return out;
}

Eigen::Vector3d vec3(const Ctx& ctx, const XMLElement* el, const char* name,
                     const Eigen::Vector3d& fallback, bool allow_scalar = false) {
  if (el->Attribute(name) == nullptr) return fallback;
  const std::vector<double> v = numberList(ctx, el, name);
  if (allow_scalar && v.size() == 1) return Eigen::Vector3d::Constant(v[0]);
  if (v.size() != 3) {
    ctx.fail(el, "attribute '" + std::string(name) + "' of " + tag(el) + " needs 3 numbers, got '" +
                     el->Attribute(name) + "'");
  }
  return {v[0], v[1], v[2]};
}

Eigen::Matrix3d rpy(double roll, double pitch, double yaw) {
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

// x y z roll pitch yaw attributes, each defaulting to 0.
Eigen::Isometry3d pose(const Ctx& ctx, const XMLElement* el) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() =
      rpy(number(ctx, el, "roll", 0.0), number(ctx, el, "pitch", 0.0), number(ctx, el, "yaw", 0.0));
  X.translation() = Eigen::Vector3d(number(ctx, el, "x", 0.0), number(ctx, el, "y", 0.0),
                                    number(ctx, el, "z", 0.0));
  return X;
}

Material material(const Ctx& ctx, const XMLElement* el, const Material& fallback) {
  Material m = fallback;
  if (const char* kind = el->Attribute("material")) {
    const std::string k = kind;
    const Eigen::Vector3d c = vec3(ctx, el, "color", m.color);
    const Eigen::Vector3d c2 = vec3(ctx, el, "color2", m.color2);
    if (k == "plain") {
      m = Material::plain(c);
    } else if (k == "glossy") {
      m = Material::glossy(c);
    } else if (k == "wood") {
      m = Material::wood();
    } else if (k == "cloth") {
      m = Material::cloth(c, c2);
    } else if (k == "tiles") {
      m = Material::tiles();
    } else if (k == "checker") {
      m = Material::checker();
    } else if (k == "white") {
      m = Material::white();
    } else if (k == "black") {
      m = Material::black();
    } else {
      ctx.fail(el, "unknown material '" + k +
                       "' (known: plain, glossy, wood, cloth, tiles, checker, white, black)");
    }
  }
  m.color = vec3(ctx, el, "color", m.color);
  m.color2 = vec3(ctx, el, "color2", m.color2);
  m.pattern_scale = number(ctx, el, "pattern_scale", m.pattern_scale);
  return m;
}

ObjectPart parsePart(const Ctx& ctx, const XMLElement* el) {
  ObjectPart p;
  const std::string name = el->Name();
  checkAttributes(ctx, el,
                  {"x", "y", "z", "roll", "pitch", "yaw", "size", "radius", "length", "material",
                   "color", "color2", "pattern_scale"});
  p.X_ObjectPart = pose(ctx, el);
  p.material = material(ctx, el, Material{});
  if (name == "box") {
    p.shape = PartShape::kBox;
    if (el->Attribute("size") == nullptr) ctx.fail(el, "<box> needs attribute 'size'");
    p.dims = vec3(ctx, el, "size", p.dims);
    if (!(p.dims.minCoeff() > 0.0)) {
      ctx.fail(el, "attribute 'size' of <box> must be > 0, got '" +
                       std::string(el->Attribute("size")) + "'");
    }
  } else if (name == "sphere") {
    p.shape = PartShape::kSphere;
    p.dims = {positive(ctx, el, "radius", requiredNumber(ctx, el, "radius")), 0.0, 0.0};
  } else if (name == "cylinder" || name == "capsule") {
    p.shape = name == "cylinder" ? PartShape::kCylinder : PartShape::kCapsule;
    p.dims = {positive(ctx, el, "radius", requiredNumber(ctx, el, "radius")),
              positive(ctx, el, "length", requiredNumber(ctx, el, "length")), 0.0};
  } else {
    ctx.fail(el, "unknown element " + tag(el) +
                     " in <object> (known: box, sphere, cylinder, "
                     "capsule)");
  }
  return p;
}

std::string defaultLabel(const std::string& name) {
  static const std::map<std::string, std::string> labels = {
      {"x_plus", "+x"},          {"x_minus", "-x"},     {"y_plus", "+y"},
      {"y_minus", "-y"},         {"z_plus", "+z"},      {"z_minus", "-z"},
      {"yaw_plus", "+yaw"},      {"yaw_minus", "-yaw"}, {"open_gripper", "open"},
      {"close_gripper", "close"}};
  const auto it = labels.find(name);
  return it != labels.end() ? it->second : name;
}

// The <pose> and <button> children shared by inline keyboards and layout files
// (perception/keyboard_layout.h schema). Returns the pose (identity when absent).
Eigen::Isometry3d parseKeyboardBody(const Ctx& ctx, const XMLElement* kb, KeyboardSpec& out) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  std::set<std::string> names;
  for (const XMLElement* el = kb->FirstChildElement(); el != nullptr;
       el = el->NextSiblingElement()) {
    const std::string name = el->Name();
    if (name == "pose") {
      checkAttributes(ctx, el, {"x", "y", "z", "roll", "pitch", "yaw"});
      X = pose(ctx, el);
    } else if (name == "button") {
      checkAttributes(ctx, el, {"name", "label", "x", "y", "width", "height"});
      KeyboardButtonSpec b;
      const char* bname = el->Attribute("name");
      if (bname == nullptr || *bname == '\0') ctx.fail(el, "<button> needs a non-empty 'name'");
      b.name = bname;
      if (!names.insert(b.name).second) ctx.fail(el, "duplicate button name '" + b.name + "'");
      b.label = el->Attribute("label") != nullptr ? el->Attribute("label") : defaultLabel(b.name);
      b.center = {number(ctx, el, "x", 0.0), number(ctx, el, "y", 0.0)};
      b.width = positive(ctx, el, "width", number(ctx, el, "width", b.width));
      b.height = positive(ctx, el, "height", number(ctx, el, "height", b.height));
      out.buttons.push_back(std::move(b));
    } else {
      ctx.fail(el, "unknown element " + tag(el) + " in <keyboard> (known: pose, button)");
    }
  }
  return X;
}

tinyxml2::XMLError readDocument(tinyxml2::XMLDocument& doc, const std::string& xml) {
  return doc.Parse(xml.c_str(), xml.size());
}

std::string resolve(const Ctx& ctx, const std::string& path) {
  fs::path p(path);
  if (p.is_relative()) p = fs::path(ctx.base_dir) / p;
  return p.lexically_normal().string();
}

std::string readFile(const std::string& path, bool& ok) {
  std::ifstream in(path, std::ios::binary);
  ok = static_cast<bool>(in);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void parseKeyboard(const Ctx& ctx, const XMLElement* el, const Eigen::Isometry3d& X_BaseWorld,
                   KeyboardSpec& kb) {
  checkAttributes(ctx, el, {"name", "layout", "sheet_width", "sheet_height"});
  kb.present = true;
  kb.sheet_size = {positive(ctx, el, "sheet_width", number(ctx, el, "sheet_width", 0.25)),
                   positive(ctx, el, "sheet_height", number(ctx, el, "sheet_height", 0.53))};
  if (const char* name = el->Attribute("name")) kb.name = name;
  if (const char* layout = el->Attribute("layout")) {
    if (el->FirstChildElement() != nullptr) {
      ctx.fail(el, "<keyboard> with a 'layout' file must not have children");
    }
    kb.layout_path = resolve(ctx, layout);
    bool ok = false;
    const std::string text = readFile(kb.layout_path, ok);
    if (!ok) ctx.fail(el, "cannot read keyboard layout '" + kb.layout_path + "'");
    tinyxml2::XMLDocument doc;
    const Ctx inner{kb.layout_path, fs::path(kb.layout_path).parent_path().string()};
    if (readDocument(doc, text) != tinyxml2::XML_SUCCESS) {
      throw WorldFileError(kb.layout_path, doc.ErrorLineNum(), doc.ErrorStr());
    }
    const XMLElement* root = doc.RootElement();
    if (root == nullptr || std::string(root->Name()) != "keyboard") {
      inner.fail(root, "the root element of a keyboard layout must be <keyboard>");
    }
    checkAttributes(inner, root, {"name", "plane_tolerance"});
    if (kb.name.empty() && root->Attribute("name") != nullptr) kb.name = root->Attribute("name");
    // A layout file's pose is in base_link (its own schema), not in the world frame.
    kb.X_BaseKeyboard = parseKeyboardBody(inner, root, kb);
  } else {
    kb.X_BaseKeyboard = X_BaseWorld * parseKeyboardBody(ctx, el, kb);
  }
  if (kb.buttons.empty()) ctx.fail(el, "<keyboard> has no buttons");
  for (const KeyboardButtonSpec& b : kb.buttons) {
    if (std::abs(b.center.x()) + b.width / 2 > kb.sheet_size.x() / 2 + 1e-9 ||
        std::abs(b.center.y()) + b.height / 2 > kb.sheet_size.y() / 2 + 1e-9) {
      std::ostringstream m;
      m << "button '" << b.name << "' leaves the " << kb.sheet_size.x() << " x "
        << kb.sheet_size.y() << " m sheet";
      ctx.fail(el, m.str());
    }
  }
}

void parseCamera(const Ctx& ctx, const XMLElement* el, const Eigen::Isometry3d& X_BaseWorld,
                 CameraSpec& cam) {
  checkAttributes(ctx, el,
                  {"x", "y", "z", "roll", "pitch", "yaw", "look_at", "width", "height", "fx", "fy",
                   "cx", "cy", "rate_hz"});
  CameraIntrinsics& k = cam.intrinsics;
  k.width = static_cast<int>(positive(ctx, el, "width", number(ctx, el, "width", k.width)));
  k.height = static_cast<int>(positive(ctx, el, "height", number(ctx, el, "height", k.height)));
  k.fx = positive(ctx, el, "fx", number(ctx, el, "fx", k.fx));
  k.fy = positive(ctx, el, "fy", number(ctx, el, "fy", k.fy));
  k.cx = number(ctx, el, "cx", k.width / 2.0);
  k.cy = number(ctx, el, "cy", k.height / 2.0);
  cam.frame_rate_hz = positive(ctx, el, "rate_hz", number(ctx, el, "rate_hz", 30.0));
  if (el->Attribute("look_at") != nullptr) {
    if (el->Attribute("roll") || el->Attribute("pitch") || el->Attribute("yaw")) {
      ctx.fail(el, "<camera> takes either 'look_at' or roll/pitch/yaw, not both");
    }
    const Eigen::Vector3d eye = X_BaseWorld * pose(ctx, el).translation();
    const Eigen::Vector3d target = X_BaseWorld * vec3(ctx, el, "look_at", Eigen::Vector3d::Zero());
    try {
      cam.X_BaseCamera = lookAt(eye, target);
    } catch (const std::invalid_argument& e) {
      ctx.fail(el, std::string("bad camera aim: ") + e.what());
    }
  } else {
    cam.X_BaseCamera = X_BaseWorld * pose(ctx, el);
  }
}

}  // namespace

WorldFileError::WorldFileError(const std::string& file, int line, const std::string& message)
    : std::runtime_error(file + ":" + std::to_string(line) + ": error: " + message),
      file_(file),
      line_(line) {}

bool TableSpec::covers(const Eigen::Vector3d& point_base) const {
  const Eigen::Vector3d p = X_BaseTable.inverse() * point_base;
  return std::abs(p.x()) <= size.x() / 2 && std::abs(p.y()) <= size.y() / 2;
}

const WorldObject* WorldDescription::find(const std::string& name) const {
  for (const WorldObject& o : objects) {
    if (o.name == name) return &o;
  }
  return nullptr;
}

Eigen::Vector3d WorldDescription::buttonCenter(const std::string& name) const {
  for (const KeyboardButtonSpec& b : keyboard.buttons) {
    if (b.name == name)
      return keyboard.X_BaseKeyboard * Eigen::Vector3d(b.center.x(), b.center.y(), 0.0);
  }
  throw std::out_of_range("world '" + this->name + "' has no keyboard button '" + name + "'");
}

WorldDescription parseWorld(const std::string& xml, const std::string& source,
                            const std::string& base_dir) {
  const Ctx ctx{source, base_dir};
  tinyxml2::XMLDocument doc;
  if (readDocument(doc, xml) != tinyxml2::XML_SUCCESS) {
    throw WorldFileError(source, doc.ErrorLineNum(), doc.ErrorStr());
  }
  const XMLElement* root = doc.RootElement();
  if (root == nullptr || std::string(root->Name()) != "world") {
    ctx.fail(root, "the root element must be <world>");
  }
  checkAttributes(ctx, root, {"name"});
  WorldDescription w;
  w.source = source;
  w.name = root->Attribute("name") != nullptr ? root->Attribute("name") : "world";

  // The robot first: it defines base_link, in which everything else is stored.
  const XMLElement* robot = root->FirstChildElement("robot");
  if (robot != nullptr) {
    checkAttributes(ctx, robot, {"x", "y", "z", "yaw", "initial_joints", "urdf"});
    w.robot.X_WorldBase = pose(ctx, robot);
    w.robot.initial_joints = numberList(ctx, robot, "initial_joints");
    if (const char* urdf = robot->Attribute("urdf")) w.robot.urdf = resolve(ctx, urdf);
  }
  const Eigen::Isometry3d X_BaseWorld = w.robot.X_WorldBase.inverse();

  std::set<std::string> seen_single;
  std::set<std::string> object_names;
  for (const XMLElement* el = root->FirstChildElement(); el != nullptr;
       el = el->NextSiblingElement()) {
    const std::string name = el->Name();
    if (name != "object" && !seen_single.insert(name).second) {
      ctx.fail(el, "more than one " + tag(el) + " in <world>");
    }
    if (name == "robot") {
      continue;
    } else if (name == "table") {
      checkAttributes(ctx, el,
                      {"x_min", "x_max", "y_min", "y_max", "top_z", "thickness", "floor_below",
                       "material", "color", "color2", "pattern_scale"});
      const double x0 = number(ctx, el, "x_min", 0.0), x1 = number(ctx, el, "x_max", 0.8);
      const double y0 = number(ctx, el, "y_min", -0.6), y1 = number(ctx, el, "y_max", 0.6);
      if (!(x1 > x0) || !(y1 > y0)) {
        std::ostringstream m;
        m << "<table> needs x_min < x_max and y_min < y_max, got x " << x0 << ".." << x1 << ", y "
          << y0 << ".." << y1;
        ctx.fail(el, m.str());
      }
      Eigen::Isometry3d X_WorldTable = Eigen::Isometry3d::Identity();
      X_WorldTable.translation() =
          Eigen::Vector3d((x0 + x1) / 2, (y0 + y1) / 2, number(ctx, el, "top_z", 0.0));
      w.table.X_BaseTable = X_BaseWorld * X_WorldTable;
      w.table.size = {x1 - x0, y1 - y0};
      w.table.thickness = positive(ctx, el, "thickness", number(ctx, el, "thickness", 0.03));
      w.table.floor_below = positive(ctx, el, "floor_below", number(ctx, el, "floor_below", 0.75));
      w.table.material = material(ctx, el, Material::wood());
    } else if (name == "camera") {
      parseCamera(ctx, el, X_BaseWorld, w.camera);
    } else if (name == "user") {
      checkAttributes(ctx, el, {"head", "look_at", "tremor"});
      w.user.tremor_amplitude = number(ctx, el, "tremor", w.user.tremor_amplitude);
      if (w.user.tremor_amplitude < 0.0) {
        ctx.fail(el, "attribute 'tremor' of <user> must be >= 0, got " +
                         std::string(el->Attribute("tremor")));
      }
      w.user.head = X_BaseWorld * vec3(ctx, el, "head", X_BaseWorld.inverse() * w.user.head);
      w.user.initial_target =
          X_BaseWorld * vec3(ctx, el, "look_at", X_BaseWorld.inverse() * w.user.initial_target);
    } else if (name == "keyboard") {
      parseKeyboard(ctx, el, X_BaseWorld, w.keyboard);
    } else if (name == "spot") {
      checkAttributes(ctx, el, {"noise", "dropout"});
      w.spot.noise = number(ctx, el, "noise", w.spot.noise);
      w.spot.dropout = number(ctx, el, "dropout", w.spot.dropout);
      if (w.spot.noise < 0.0 || w.spot.dropout < 0.0 || w.spot.dropout > 1.0) {
        std::ostringstream m;
        m << "<spot> needs noise >= 0 and dropout in 0..1, got noise " << w.spot.noise
          << ", dropout " << w.spot.dropout;
        ctx.fail(el, m.str());
      }
    } else if (name == "lighting") {
      checkAttributes(ctx, el, {"ambient", "key", "key_position", "exposure"});
      w.lighting.ambient = vec3(ctx, el, "ambient", w.lighting.ambient, true);
      w.lighting.key = vec3(ctx, el, "key", w.lighting.key, true);
      w.lighting.key_position = X_BaseWorld * vec3(ctx, el, "key_position",
                                                   X_BaseWorld.inverse() * w.lighting.key_position);
      w.lighting.exposure = positive(ctx, el, "exposure", number(ctx, el, "exposure", 1.0));
    } else if (name == "object") {
      checkAttributes(ctx, el, {"name", "x", "y", "z", "roll", "pitch", "yaw", "graspable"});
      WorldObject o;
      o.line = el->GetLineNum();
      const char* oname = el->Attribute("name");
      if (oname == nullptr || *oname == '\0') ctx.fail(el, "<object> needs a non-empty 'name'");
      o.name = oname;
      if (!object_names.insert(o.name).second) {
        ctx.fail(el, "duplicate object name '" + o.name + "'");
      }
      o.X_BaseObject = X_BaseWorld * pose(ctx, el);
      if (el->QueryBoolAttribute("graspable", &o.graspable) == tinyxml2::XML_WRONG_ATTRIBUTE_TYPE) {
        ctx.fail(el, "attribute 'graspable' of <object> must be true or false, got '" +
                         std::string(el->Attribute("graspable")) + "'");
      }
      for (const XMLElement* part = el->FirstChildElement(); part != nullptr;
           part = part->NextSiblingElement()) {
        o.parts.push_back(parsePart(ctx, part));
      }
      if (o.parts.empty()) ctx.fail(el, "<object> '" + o.name + "' has no shapes");
      w.objects.push_back(std::move(o));
    } else {
      ctx.fail(el, "unknown element " + tag(el) +
                       " in <world> (known: robot, table, camera, user, keyboard, spot, lighting, "
                       "object)");
    }
  }
  if (seen_single.count("camera") == 0) ctx.fail(root, "<world> needs a <camera>");
  return w;
}

WorldDescription loadWorldFile(const std::string& path) {
  bool ok = false;
  const std::string text = readFile(path, ok);
  if (!ok) throw WorldFileError(path, 0, "cannot read world file");
  return parseWorld(text, path, fs::path(path).parent_path().string());
}

}  // namespace laserbt::drivers::sim::world
