#include "motion/motion_config.h"

#include <tinyxml2.h>

#include <cstdint>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <variant>

namespace laserbt::motion {
namespace {

using Field = std::variant<double*, int*, bool*, std::string*, std::uint64_t*>;

[[noreturn]] void fail(const std::string& source, int line, const std::string& what) {
  throw std::runtime_error(source + ":" + std::to_string(line) + ": " + what);
}

void apply(const tinyxml2::XMLElement& e, const std::map<std::string, Field>& fields,
           const std::string& source) {
  for (const tinyxml2::XMLAttribute* a = e.FirstAttribute(); a; a = a->Next()) {
    const auto it = fields.find(a->Name());
    if (it == fields.end()) {
      fail(source, e.GetLineNum(),
           std::string("unknown attribute '") + a->Name() + "' on <" + e.Name() + ">");
    }
    const std::string value = a->Value();
    const auto bad = [&](const char* kind) {
      fail(source, e.GetLineNum(),
           std::string("<") + e.Name() + "> " + a->Name() + "=\"" + value + "\" is not " + kind);
    };
    if (auto* d = std::get_if<double*>(&it->second)) {
      if (a->QueryDoubleValue(*d) != tinyxml2::XML_SUCCESS) bad("a number");
    } else if (auto* i = std::get_if<int*>(&it->second)) {
      if (a->QueryIntValue(*i) != tinyxml2::XML_SUCCESS) bad("an integer");
    } else if (auto* u = std::get_if<std::uint64_t*>(&it->second)) {
      std::uint64_t v = 0;
      if (a->QueryUnsigned64Value(&v) != tinyxml2::XML_SUCCESS) bad("a non-negative integer");
      **u = v;
    } else if (auto* b = std::get_if<bool*>(&it->second)) {
      if (a->QueryBoolValue(*b) != tinyxml2::XML_SUCCESS) bad("true or false");
    } else {
      *std::get<std::string*>(it->second) = value;
    }
  }
}

}  // namespace

MotionConfig parseMotionConfig(const std::string& xml, const std::string& source) {
  tinyxml2::XMLDocument doc;
  if (doc.Parse(xml.c_str(), xml.size()) != tinyxml2::XML_SUCCESS) {
    fail(source, doc.ErrorLineNum(), std::string("XML error: ") + doc.ErrorStr());
  }
  const tinyxml2::XMLElement* root = doc.RootElement();
  if (root == nullptr || std::string(root->Name()) != "motion") {
    fail(source, root ? root->GetLineNum() : 1, "the root element must be <motion>");
  }
  MotionConfig c;
  auto& col = c.collision;
  auto& pl = c.planner;
  auto& tw = c.twist;
  const std::map<std::string, std::map<std::string, Field>> schema = {
      {"collision",
       {{"robot_padding", &col.robot_padding},
        {"box_padding", &col.box_padding},
        {"octree_padding", &col.octree_padding},
        {"grid_cell_size", &col.grid_cell_size},
        {"gripper_position", &col.gripper_position},
        {"self_collision", &col.self_collision}}},
      {"planner",
       {{"name", &pl.planner},
        {"timeout", &pl.timeout},
        {"max_collision_checks", &pl.max_collision_checks},
        {"motion_resolution", &pl.motion_resolution},
        {"try_direct_path", &pl.try_direct_path},
        {"max_goal_configurations", &pl.max_goal_configurations},
        {"range", &pl.range},
        {"simplify", &pl.simplify},
        {"shortcut_attempts", &pl.shortcut_attempts},
        {"velocity_scale", &pl.velocity_scale},
        {"acceleration_scale", &pl.acceleration_scale}}},
      {"twist",
       {{"watchdog_timeout", &tw.watchdog_timeout},
        {"nominal_period", &tw.nominal_period},
        {"max_linear_speed", &tw.max_linear_speed},
        {"max_angular_speed", &tw.max_angular_speed},
        {"singularity_slowdown_threshold", &tw.singularity_slowdown_threshold},
        {"singularity_halt_threshold", &tw.singularity_halt_threshold},
        {"damping", &tw.damping},
        {"joint_limit_margin", &tw.joint_limit_margin},
        {"joint_limit_stop", &tw.joint_limit_stop},
        {"collision_slowdown_distance", &tw.collision_slowdown_distance},
        {"collision_stop_distance", &tw.collision_stop_distance},
        {"velocity_scale", &tw.velocity_scale},
        {"acceleration_scale", &tw.acceleration_scale}}},
  };
  for (const tinyxml2::XMLElement* e = root->FirstChildElement(); e; e = e->NextSiblingElement()) {
    const auto it = schema.find(e->Name());
    if (it == schema.end()) {
      fail(source, e->GetLineNum(),
           std::string("unknown element <") + e->Name() + "> (known: collision, planner, twist)");
    }
    apply(*e, it->second, source);
  }
  return c;
}

MotionConfig loadMotionConfig(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ":0: cannot read the motion config");
  std::ostringstream ss;
  ss << in.rdbuf();
  return parseMotionConfig(ss.str(), path);
}

}  // namespace laserbt::motion
