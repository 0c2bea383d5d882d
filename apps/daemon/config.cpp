#include "apps/daemon/config.h"

#include <tinyxml2.h>

#include <charconv>
#include <cmath>
#include <fstream>
#include <optional>
#include <set>
#include <sstream>

namespace laserbt::daemon {

namespace {

std::string formatError(const std::string& file, int line, const std::string& message) {
  return file + ":" + std::to_string(line) + ": error: " + message;
}

class Parser {
 public:
  Parser(std::string file_name, std::filesystem::path base_dir)
      : file_(std::move(file_name)), base_(std::move(base_dir)) {}

  DaemonConfig parse(const std::string& xml) {
    tinyxml2::XMLDocument doc;
    if (doc.Parse(xml.data(), xml.size()) != tinyxml2::XML_SUCCESS) {
      fail(doc.ErrorLineNum(), std::string("malformed XML: ") + doc.ErrorStr());
    }
    const tinyxml2::XMLElement* root = doc.RootElement();
    if (root == nullptr) fail(1, "empty document");
    if (std::string(root->Name()) != "laserbt_daemon") {
      fail(root->GetLineNum(),
           "the root element must be <laserbt_daemon>, not <" + std::string(root->Name()) + ">");
    }
    checkAttributes(root, {"version"});
    if (const char* v = root->Attribute("version"); v != nullptr && std::string(v) != "1") {
      fail(root->GetLineNum(), "unsupported version '" + std::string(v) + "' (known: 1)");
    }
    DaemonConfig config;
    std::set<std::string> seen;
    for (const auto* e = root->FirstChildElement(); e != nullptr; e = e->NextSiblingElement()) {
      const std::string name = e->Name();
      if (!seen.insert(name).second) fail(e->GetLineNum(), "<" + name + "> is given twice");
      if (name == "devices") {
        parseDevices(e, config);
      } else if (name == "tree") {
        checkAttributes(e, {"file", "main_tree", "autostart"});
        config.tree_file = path(e, "file", true);
        config.main_tree = text(e, "main_tree", "");
        config.autostart = boolean(e, "autostart", false);
      } else if (name == "keyboard_layout") {
        checkAttributes(e, {"file"});
        config.keyboard_layout = path(e, "file", true);
      } else if (name == "calibration") {
        checkAttributes(e, {"file"});
        config.calibration = path(e, "file", true);
      } else if (name == "robot_model") {
        checkAttributes(e, {"file"});
        config.robot_model = path(e, "file", true);
      } else if (name == "perception") {
        checkAttributes(e, {"detector", "gate", "steady_s", "steady_px", "split_rise_m", "up"});
        config.perception_line = e->GetLineNum();
        config.detector = text(e, "detector", "combined");
        if (config.detector.empty()) fail(e->GetLineNum(), "attribute 'detector' is empty");
        config.spot_gate = fraction(e, "gate", config.spot_gate);
        config.steady.steady_for_s = nonNegative(e, "steady_s", config.steady.steady_for_s);
        config.steady.steady_px = positive(e, "steady_px", config.steady.steady_px);
        config.split_rise_m = nonNegative(e, "split_rise_m", config.split_rise_m);
        config.up = direction(e, "up", config.up);
      } else if (name == "run_log") {
        checkAttributes(e, {"file"});
        config.run_log = path(e, "file", true);
      } else if (name == "record") {
        checkAttributes(e, {"dir", "png_compression", "max_frames"});
        RecordConfig r;
        r.dir = path(e, "dir", true);
        r.png_compression = static_cast<int>(count(e, "png_compression", r.png_compression, 9));
        r.max_frames = count(e, "max_frames", r.max_frames, 1000000000);
        r.line = e->GetLineNum();
        config.record = r;
      } else if (name == "rates") {
        parseRates(e, config.rates);
      } else if (name == "api") {
        parseApi(e, config.api);
      } else {
        fail(e->GetLineNum(),
             "unknown element <" + name +
                 "> (known: devices, tree, keyboard_layout, calibration, robot_model, perception, "
                 "run_log, record, rates, api)");
      }
    }
    if (!config.camera) fail(root->GetLineNum(), "no <camera> device in <devices>");
    if (!config.arm) fail(root->GetLineNum(), "no <arm> device in <devices>");
    if (config.tree_file.empty()) fail(root->GetLineNum(), "no <tree file=\"...\"/>");
    return config;
  }

 private:
  [[noreturn]] void fail(int line, const std::string& message) const {
    throw ConfigError(file_, line, message);
  }

  void checkAttributes(const tinyxml2::XMLElement* e, std::set<std::string> known) const {
    for (const auto* a = e->FirstAttribute(); a != nullptr; a = a->Next()) {
      if (known.count(a->Name()) == 0) {
        std::string list;
        for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
        fail(e->GetLineNum(), "unknown attribute '" + std::string(a->Name()) + "' on <" +
                                  e->Name() + "> (known: " + list + ")");
      }
    }
  }

  std::string text(const tinyxml2::XMLElement* e, const char* attr, const std::string& fallback,
                   bool required = false) const {
    const char* v = e->Attribute(attr);
    if (v == nullptr) {
      if (required) {
        fail(e->GetLineNum(),
             "<" + std::string(e->Name()) + "> needs the attribute '" + attr + "'");
      }
      return fallback;
    }
    return v;
  }

  std::filesystem::path path(const tinyxml2::XMLElement* e, const char* attr, bool required) const {
    const std::string v = text(e, attr, "", required);
    if (v.empty()) {
      if (required) fail(e->GetLineNum(), std::string("attribute '") + attr + "' is empty");
      return {};
    }
    std::filesystem::path p(v);
    return p.is_absolute() ? p.lexically_normal() : (base_ / p).lexically_normal();
  }

  bool boolean(const tinyxml2::XMLElement* e, const char* attr, bool fallback) const {
    const char* v = e->Attribute(attr);
    if (v == nullptr) return fallback;
    const std::string s = v;
    if (s == "true" || s == "1") return true;
    if (s == "false" || s == "0") return false;
    fail(e->GetLineNum(),
         std::string("attribute '") + attr + "': '" + s + "' is not a boolean (true/false/1/0)");
  }

  // A number above 0 (at least 0 with `zero_ok`) and, when `max` is given, at most `max`;
  // `fallback` when absent.
  double number(const tinyxml2::XMLElement* e, const char* attr, double fallback,
                std::optional<double> max, const char* allowed, bool zero_ok = false) const {
    const char* v = e->Attribute(attr);
    if (v == nullptr) return fallback;
    const std::string s = v;
    double out = 0.0;
    const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
    if (s.empty() || ec != std::errc{} || end != s.data() + s.size() || !std::isfinite(out) ||
        out < 0.0 || (out == 0.0 && !zero_ok) || (max && out > *max)) {
      fail(e->GetLineNum(), std::string("attribute '") + attr + "': '" + s + "' is not " + allowed);
    }
    return out;
  }

  // A whole number from 0 to `max`; `fallback` when absent.
  long count(const tinyxml2::XMLElement* e, const char* attr, long fallback, long max) const {
    const std::string allowed = "a whole number from 0 to " + std::to_string(max);
    const double v = number(e, attr, static_cast<double>(fallback), static_cast<double>(max),
                            allowed.c_str(), true);
    if (v != std::floor(v)) {
      fail(e->GetLineNum(),
           std::string("attribute '") + attr + "': '" + e->Attribute(attr) + "' is not " + allowed);
    }
    return static_cast<long>(v);
  }

  double positive(const tinyxml2::XMLElement* e, const char* attr, double fallback) const {
    return number(e, attr, fallback, std::nullopt, "a positive number");
  }

  double nonNegative(const tinyxml2::XMLElement* e, const char* attr, double fallback) const {
    return number(e, attr, fallback, std::nullopt, "a number >= 0", true);
  }

  // A number in (0, 1]: 0 is excluded because a gate of 0 would accept every candidate.
  double fraction(const tinyxml2::XMLElement* e, const char* attr, double fallback) const {
    return number(e, attr, fallback, 1.0, "a number in (0, 1]");
  }

  // Three finite numbers separated by spaces, not all 0; `fallback` when absent.
  Eigen::Vector3d direction(const tinyxml2::XMLElement* e, const char* attr,
                            const Eigen::Vector3d& fallback) const {
    const char* v = e->Attribute(attr);
    if (v == nullptr) return fallback;
    const std::string s = v;
    std::istringstream in(s);
    Eigen::Vector3d out;
    std::string extra;
    if (!(in >> out.x() >> out.y() >> out.z()) || (in >> extra) || !out.allFinite() ||
        out.norm() == 0.0) {
      fail(e->GetLineNum(), std::string("attribute '") + attr + "': '" + s +
                                "' is not a direction (three numbers 'x y z', not all 0)");
    }
    return out;
  }

  void parseDevices(const tinyxml2::XMLElement* devices, DaemonConfig& config) const {
    checkAttributes(devices, {});
    for (const auto* e = devices->FirstChildElement(); e != nullptr; e = e->NextSiblingElement()) {
      const std::string name = e->Name();
      std::optional<DeviceConfig>* slot = nullptr;
      if (name == "camera") slot = &config.camera;
      if (name == "arm") slot = &config.arm;
      if (name == "gripper") slot = &config.gripper;
      if (name == "feedback") slot = &config.feedback;
      if (slot == nullptr) {
        fail(e->GetLineNum(),
             "unknown device <" + name + "> (known: camera, arm, gripper, feedback)");
      }
      if (slot->has_value()) fail(e->GetLineNum(), "device <" + name + "> is given twice");
      checkAttributes(e, {"source", "library"});
      DeviceConfig device;
      device.line = e->GetLineNum();
      device.source = text(e, "source", "plugin");
      if (device.source.empty()) fail(e->GetLineNum(), "attribute 'source' is empty");
      if (device.source == "plugin") {
        device.library = path(e, "library", true);
      } else if (e->Attribute("library") != nullptr) {
        fail(e->GetLineNum(),
             "attribute 'library' is only for source=\"plugin\", not \"" + device.source + "\"");
      }
      for (const auto* p = e->FirstChildElement(); p != nullptr; p = p->NextSiblingElement()) {
        if (std::string(p->Name()) != "param") {
          fail(p->GetLineNum(),
               "unknown element <" + std::string(p->Name()) + "> in <" + name + "> (known: param)");
        }
        checkAttributes(p, {"key", "value"});
        const std::string key = text(p, "key", "", true);
        const std::string value = text(p, "value", "", true);
        if (key.empty()) fail(p->GetLineNum(), "parameter key is empty");
        if (!device.parameters.emplace(key, value).second) {
          fail(p->GetLineNum(), "parameter '" + key + "' is given twice");
        }
      }
      *slot = std::move(device);
    }
  }

  void parseRates(const tinyxml2::XMLElement* e, RateConfig& rates) const {
    checkAttributes(e, {"tree_hz", "control_hz", "camera_timeout_s", "command_timeout_s",
                        "reload_poll_s", "run_log_period_s"});
    rates.tree_hz = positive(e, "tree_hz", rates.tree_hz);
    rates.control_hz = positive(e, "control_hz", rates.control_hz);
    rates.camera_timeout =
        fromSeconds(positive(e, "camera_timeout_s", toSeconds(rates.camera_timeout)));
    rates.command_timeout =
        fromSeconds(positive(e, "command_timeout_s", toSeconds(rates.command_timeout)));
    rates.reload_poll = fromSeconds(positive(e, "reload_poll_s", toSeconds(rates.reload_poll)));
    rates.run_log_period =
        fromSeconds(positive(e, "run_log_period_s", toSeconds(rates.run_log_period)));
  }

  void parseApi(const tinyxml2::XMLElement* e, ApiConfig& api) const {
    checkAttributes(e, {"listen", "token", "enabled"});
    api.token = text(e, "token", "");
    api.enabled = boolean(e, "enabled", true);
    if (const char* listen = e->Attribute("listen"); listen != nullptr) {
      try {
        api = parseListenAddress(listen, api);
      } catch (const std::invalid_argument& ex) {
        fail(e->GetLineNum(), ex.what());
      }
    }
    try {
      if (api.enabled) checkApiSecurity(api);
    } catch (const std::invalid_argument& ex) {
      fail(e->GetLineNum(), ex.what());
    }
  }

  std::string file_;
  std::filesystem::path base_;
};

}  // namespace

ConfigError::ConfigError(const std::string& file, int line, const std::string& message)
    : std::runtime_error(formatError(file, line, message)), file_(file), line_(line) {}

DaemonConfig loadDaemonConfig(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw ConfigError(file.string(), 0, "cannot open the daemon config");
  std::ostringstream text;
  text << in.rdbuf();
  const std::filesystem::path dir = std::filesystem::absolute(file).parent_path();
  DaemonConfig config = parseDaemonConfig(text.str(), file.string(), dir);
  config.file = file;
  return config;
}

DaemonConfig parseDaemonConfig(const std::string& xml, const std::string& file_name,
                               const std::filesystem::path& base_dir) {
  return Parser(file_name, base_dir).parse(xml);
}

ApiConfig parseListenAddress(const std::string& text, ApiConfig base) {
  const auto colon = text.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == text.size()) {
    throw std::invalid_argument("listen address '" + text + "' is not HOST:PORT");
  }
  std::string host = text.substr(0, colon);
  if (host.size() >= 2 && host.front() == '[' && host.back() == ']') {
    host = host.substr(1, host.size() - 2);
  }
  const std::string port_text = text.substr(colon + 1);
  int port = -1;
  const auto [end, ec] =
      std::from_chars(port_text.data(), port_text.data() + port_text.size(), port);
  if (ec != std::errc{} || end != port_text.data() + port_text.size() || port < 0 || port > 65535) {
    throw std::invalid_argument("listen address '" + text + "': port '" + port_text +
                                "' is not 0..65535");
  }
  base.host = host;
  base.port = port;
  return base;
}

bool isLoopback(const std::string& host) {
  return host == "localhost" || host == "::1" || host.rfind("127.", 0) == 0;
}

void checkApiSecurity(const ApiConfig& api) {
  if (!isLoopback(api.host) && api.token.empty()) {
    throw std::invalid_argument("the control API would listen on non-loopback address '" +
                                api.host + "' without a token; set <api token=\"...\"/>");
  }
}

}  // namespace laserbt::daemon
