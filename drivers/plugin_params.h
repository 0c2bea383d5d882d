#pragma once
// Typed access to a plugin's key=value parameters, for plugin authors. Header-only so that a
// plugin needs no laserbt library to link against. Every getter throws std::invalid_argument
// naming the key and the offending text; inside a factory, guardedCreate() (plugin_abi.h)
// turns that into the factory's error message.

#include <charconv>
#include <cstddef>
#include <map>
#include <set>
#include <stdexcept>
#include <string>
#include <system_error>
#include <vector>

#include "drivers/plugin_abi.h"

namespace laserbt::drivers::plugin {

class Parameters {
 public:
  /// Throws std::invalid_argument for a null key/value or a key given twice.
  Parameters(const laserbt_driver_param* params, std::size_t count) {
    for (std::size_t i = 0; i < count; ++i) {
      if (params[i].key == nullptr || params[i].value == nullptr) {
        throw std::invalid_argument("parameter " + std::to_string(i) + " has a null key or value");
      }
      if (!values_.emplace(params[i].key, params[i].value).second) {
        throw std::invalid_argument("parameter '" + std::string(params[i].key) +
                                    "' is given twice");
      }
    }
  }

  bool has(const std::string& key) const { return values_.count(key) != 0; }

  std::string getString(const std::string& key, const std::string& fallback) {
    used_.insert(key);
    const auto it = values_.find(key);
    return it == values_.end() ? fallback : it->second;
  }

  double getDouble(const std::string& key, double fallback) {
    used_.insert(key);
    const auto it = values_.find(key);
    return it == values_.end() ? fallback : parseDouble(key, it->second);
  }

  long getInt(const std::string& key, long fallback) {
    used_.insert(key);
    const auto it = values_.find(key);
    if (it == values_.end()) return fallback;
    long v = 0;
    const std::string& s = it->second;
    const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (ec != std::errc{} || end != s.data() + s.size() || s.empty()) {
      throw std::invalid_argument("parameter '" + key + "': '" + s + "' is not an integer");
    }
    return v;
  }

  bool getBool(const std::string& key, bool fallback) {
    used_.insert(key);
    const auto it = values_.find(key);
    if (it == values_.end()) return fallback;
    if (it->second == "true" || it->second == "1") return true;
    if (it->second == "false" || it->second == "0") return false;
    throw std::invalid_argument("parameter '" + key + "': '" + it->second +
                                "' is not a boolean (true/false/1/0)");
  }

  /// A comma-separated list of numbers, e.g. "0.1,-0.5,0".
  std::vector<double> getDoubleList(const std::string& key, const std::vector<double>& fallback) {
    used_.insert(key);
    const auto it = values_.find(key);
    if (it == values_.end()) return fallback;
    std::vector<double> out;
    const std::string& s = it->second;
    std::size_t begin = 0;
    while (true) {
      const std::size_t comma = s.find(',', begin);
      out.push_back(parseDouble(key, s.substr(begin, comma - begin)));
      if (comma == std::string::npos) break;
      begin = comma + 1;
    }
    return out;
  }

  /// Throws std::invalid_argument listing every key no getter asked for (a typo in the
  /// config) together with the keys that were asked for. Call after reading all parameters.
  void rejectUnknown() const {
    std::string unknown;
    for (const auto& [key, value] : values_) {
      if (used_.count(key) == 0) unknown += (unknown.empty() ? "'" : ", '") + key + "'";
    }
    if (unknown.empty()) return;
    std::string known;
    for (const auto& key : used_) known += (known.empty() ? "" : ", ") + key;
    throw std::invalid_argument("unknown parameter " + unknown + " (known: " + known + ")");
  }

 private:
  static double parseDouble(const std::string& key, const std::string& s) {
    double v = 0.0;
    const char* first = s.data();
    const char* last = s.data() + s.size();
    while (first != last && *first == ' ') ++first;
    while (last != first && *(last - 1) == ' ') --last;
    const auto [end, ec] = std::from_chars(first, last, v);
    if (first == last || ec != std::errc{} || end != last) {
      throw std::invalid_argument("parameter '" + key + "': '" + s + "' is not a number");
    }
    return v;
  }

  std::map<std::string, std::string> values_;
  std::set<std::string> used_;
};

}  // namespace laserbt::drivers::plugin
