#pragma once
// Port declarations. A node class lists its ports once, in `static PortsList providedPorts()`.

#include <any>
#include <optional>
#include <string>
#include <vector>

#include "bt_nodes/types.h"

namespace laserbt::bt {

enum class PortDirection { Input, Output, InOut };

std::string_view toString(PortDirection direction);  // "input", "output", "inout"

struct PortInfo {
  std::string name;
  PortDirection direction = PortDirection::Input;
  const TypeInfo* type = nullptr;
  std::string description;
  std::optional<std::string> default_value;  ///< text form; also may be "{key}"
  bool is_script = false;                    ///< the text is a script, parsed at load time
  /// Extra rule for literal values, checked when the tree loads: returns an error text, or an
  /// empty string when the (parsed) value is acceptable.
  std::string (*check)(const std::any& value) = nullptr;

  /// An input without a default must be given in the XML.
  bool required() const { return direction != PortDirection::Output && !default_value; }
};

using PortsList = std::vector<PortInfo>;

template <class T>
PortInfo InputPort(std::string name, std::string description = {}) {
  return {std::move(name), PortDirection::Input, &typeInfo<T>(), std::move(description),
          std::nullopt};
}
template <class T>
PortInfo InputPort(std::string name, const T& default_value, std::string description) {
  return {std::move(name), PortDirection::Input, &typeInfo<T>(), std::move(description),
          Convert<T>::toString(default_value)};
}
/// Input whose default is given as text (e.g. a blackboard reference "{target}").
template <class T>
PortInfo InputPortText(std::string name, std::string default_text, std::string description) {
  return {std::move(name), PortDirection::Input, &typeInfo<T>(), std::move(description),
          std::move(default_text)};
}
template <class T>
PortInfo OutputPort(std::string name, std::string description = {}) {
  return {std::move(name), PortDirection::Output, &typeInfo<T>(), std::move(description),
          std::nullopt};
}
template <class T>
PortInfo OutputPort(std::string name, std::string default_key, std::string description) {
  return {std::move(name), PortDirection::Output, &typeInfo<T>(), std::move(description),
          std::move(default_key)};
}
template <class T>
PortInfo BidirectionalPort(std::string name, std::string description = {}) {
  return {std::move(name), PortDirection::InOut, &typeInfo<T>(), std::move(description),
          std::nullopt};
}
/// An input holding a script (Script, ScriptCondition, Precondition's `if`).
inline PortInfo ScriptPort(std::string name, std::string description) {
  PortInfo p{std::move(name), PortDirection::Input, &typeInfo<std::string>(),
             std::move(description), std::nullopt};
  p.is_script = true;
  return p;
}

/// The same port, with a load-time rule for its literal values.
inline PortInfo checked(PortInfo port, std::string (*check)(const std::any&)) {
  port.check = check;
  return port;
}
/// Rule: an int that is not negative.
std::string nonNegativeInt(const std::any& value);

/// "{key}" -> "key"; anything else -> nullopt. Whitespace inside the braces is not allowed.
std::optional<std::string_view> blackboardKey(std::string_view text);

}  // namespace laserbt::bt
