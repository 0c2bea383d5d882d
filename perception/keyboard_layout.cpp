#include "perception/keyboard_layout.h"

#include <tinyxml2.h>

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

namespace laserbt::perception {

LayoutError::LayoutError(const std::string& file, int line, const std::string& message)
    : std::runtime_error(file + ":" + std::to_string(line) + ": error: " + message),
      file_(file),
      line_(line) {}

std::optional<std::string> KeyboardLayout::buttonAt(const Eigen::Vector3d& point_base) const {
  const Eigen::Vector3d p = X_BaseKeyboard.inverse() * point_base;
  if (!(std::abs(p.z()) <= plane_tolerance_m)) return std::nullopt;  // also rejects NaN
  for (const KeyboardButton& b : buttons) {
    if (std::abs(p.x() - b.center.x()) <= 0.5 * b.width &&
        std::abs(p.y() - b.center.y()) <= 0.5 * b.height) {
      return b.name;
    }
  }
  return std::nullopt;
}

const KeyboardButton* KeyboardLayout::find(const std::string& name) const {
  for (const KeyboardButton& b : buttons) {
    if (b.name == name) return &b;
  }
  return nullptr;
}

Eigen::Vector3d KeyboardLayout::buttonCenterInBase(const std::string& name) const {
  const KeyboardButton* b = find(name);
  if (b == nullptr)
    throw std::out_of_range("keyboard '" + this->name + "': no button '" + name + "'");
  return X_BaseKeyboard * Eigen::Vector3d(b->center.x(), b->center.y(), 0.0);
}

namespace {

double attribute(const tinyxml2::XMLElement* e, const char* name, double fallback, bool required,
                 const std::string& file) {
  const char* text = e->Attribute(name);
  if (text == nullptr) {
    if (required) {
      throw LayoutError(file, e->GetLineNum(),
                        "<" + std::string(e->Name()) + "> needs attribute '" + name + "'");
    }
    return fallback;
  }
  double value = 0.0;
  if (e->QueryDoubleAttribute(name, &value) != tinyxml2::XML_SUCCESS || !std::isfinite(value)) {
    throw LayoutError(file, e->GetLineNum(),
                      "attribute '" + std::string(name) + "' is not a number: '" + text + "'");
  }
  return value;
}

}  // namespace

KeyboardLayout parseKeyboardLayout(const std::string& xml, const std::string& file) {
  tinyxml2::XMLDocument doc;
  if (doc.Parse(xml.c_str(), xml.size()) != tinyxml2::XML_SUCCESS) {
    throw LayoutError(file, doc.ErrorLineNum(), std::string("malformed XML: ") + doc.ErrorStr());
  }
  const tinyxml2::XMLElement* root = doc.RootElement();
  if (root == nullptr || std::string(root->Name()) != "keyboard") {
    throw LayoutError(file, root ? root->GetLineNum() : 1, "root element must be <keyboard>");
  }
  KeyboardLayout layout;
  layout.name = root->Attribute("name") ? root->Attribute("name") : "";
  layout.plane_tolerance_m = attribute(root, "plane_tolerance", 0.03, false, file);
  if (!(layout.plane_tolerance_m > 0.0)) {
    throw LayoutError(
        file, root->GetLineNum(),
        "plane_tolerance must be > 0, got " + std::to_string(layout.plane_tolerance_m));
  }
  bool have_pose = false;
  std::set<std::string> names;
  for (const tinyxml2::XMLElement* e = root->FirstChildElement(); e != nullptr;
       e = e->NextSiblingElement()) {
    const std::string tag = e->Name();
    if (tag == "pose") {
      if (have_pose) throw LayoutError(file, e->GetLineNum(), "more than one <pose>");
      have_pose = true;
      const Eigen::Vector3d t(attribute(e, "x", 0, true, file), attribute(e, "y", 0, true, file),
                              attribute(e, "z", 0, false, file));
      const double roll = attribute(e, "roll", 0, false, file);
      const double pitch = attribute(e, "pitch", 0, false, file);
      const double yaw = attribute(e, "yaw", 0, false, file);
      layout.X_BaseKeyboard = Eigen::Translation3d(t) *
                              Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                              Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                              Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX());
    } else if (tag == "button") {
      KeyboardButton b;
      const char* name = e->Attribute("name");
      if (name == nullptr || std::string(name).empty()) {
        throw LayoutError(file, e->GetLineNum(), "<button> needs a non-empty 'name'");
      }
      b.name = name;
      if (!names.insert(b.name).second) {
        throw LayoutError(file, e->GetLineNum(), "duplicate button name '" + b.name + "'");
      }
      b.center = {attribute(e, "x", 0, true, file), attribute(e, "y", 0, true, file)};
      b.width = attribute(e, "width", 0.105, false, file);
      b.height = attribute(e, "height", 0.099, false, file);
      if (!(b.width > 0.0) || !(b.height > 0.0)) {
        throw LayoutError(file, e->GetLineNum(),
                          "button '" + b.name + "' needs positive width and height, got " +
                              std::to_string(b.width) + " x " + std::to_string(b.height));
      }
      layout.buttons.push_back(std::move(b));
    } else {
      throw LayoutError(file, e->GetLineNum(), "unknown element <" + tag + "> in <keyboard>");
    }
  }
  if (!have_pose) throw LayoutError(file, root->GetLineNum(), "<keyboard> needs a <pose>");
  if (layout.buttons.empty())
    throw LayoutError(file, root->GetLineNum(), "<keyboard> has no <button>");
  return layout;
}

KeyboardLayout loadKeyboardLayout(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw LayoutError(path, 0, "cannot open file");
  std::stringstream ss;
  ss << in.rdbuf();
  return parseKeyboardLayout(ss.str(), path);
}

}  // namespace laserbt::perception
