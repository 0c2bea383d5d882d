#include "bt_nodes/ports.h"

namespace laserbt::bt {

std::string_view toString(PortDirection direction) {
  switch (direction) {
    case PortDirection::Input:
      return "input";
    case PortDirection::Output:
      return "output";
    case PortDirection::InOut:
      return "inout";
  }
  return "?";
}

std::string nonNegativeInt(const std::any& value) {
  const int* v = std::any_cast<int>(&value);
  if (v && *v < 0) return "must not be negative, not " + std::to_string(*v);
  return {};
}

std::optional<std::string_view> blackboardKey(std::string_view text) {
  if (text.size() < 3 || text.front() != '{' || text.back() != '}') return std::nullopt;
  const std::string_view key = text.substr(1, text.size() - 2);
  for (char c : key) {
    if (c == '{' || c == '}' || c == ' ' || c == '\t' || c == '\n') return std::nullopt;
  }
  return key;
}

}  // namespace laserbt::bt
