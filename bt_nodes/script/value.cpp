#include <charconv>
#include <stdexcept>
#include <string>

#include "bt_nodes/script/script.h"

namespace laserbt::bt::script {
const char* typeName(Value::Type type) {
  switch (type) {
    case Value::Type::Empty:
      return "Empty";
    case Value::Type::Bool:
      return "Bool";
    case Value::Type::Int:
      return "Int";
    case Value::Type::Double:
      return "Double";
    case Value::Type::String:
      return "String";
  }
  return "?";
}

void Value::wrongType(const char* accessor) const {
  throw std::logic_error(std::string("script::Value::") + accessor + " called on a " +
                         typeName(type_) + " value '" + toString() + "'");
}

Value& Value::assignSlow(const Value& other) {
  if (this == &other) {
    return *this;
  }
  if (type_ == Type::String && other.type_ == Type::String) {
    s_ = other.s_;
    return *this;
  }
  if (other.type_ == Type::String) {
    new (&s_) std::string(other.s_);  // may throw: leave *this unchanged until it succeeds
    type_ = Type::String;
    return *this;
  }
  destroy();
  type_ = other.type_;
  copyFrom(other);
  return *this;
}

Value& Value::assignSlow(Value&& other) noexcept {
  if (this == &other) {
    return *this;
  }
  if (type_ == Type::String && other.type_ == Type::String) {
    s_ = std::move(other.s_);
    return *this;
  }
  destroy();
  type_ = other.type_;
  moveFrom(std::move(other));
  return *this;
}

bool operator==(const Value& a, const Value& b) {
  if (a.type_ != b.type_) {
    return false;
  }
  switch (a.type_) {
    case Value::Type::Empty:
      return true;
    case Value::Type::Bool:
      return a.b_ == b.b_;
    case Value::Type::Int:
      return a.i_ == b.i_;
    case Value::Type::Double:
      return a.d_ == b.d_;
    case Value::Type::String:
      return a.s_ == b.s_;
  }
  return false;
}

std::string Value::toString() const {
  switch (type()) {
    case Type::Empty:
      return {};
    case Type::Bool:
      return b_ ? "true" : "false";
    case Type::Int:
      return std::to_string(i_);
    case Type::Double: {
      // Shortest text that reads back to the same double: 2.5 -> "2.5", 0.1 -> "0.1".
      char buffer[32];
      const auto result = std::to_chars(buffer, buffer + sizeof buffer, d_);
      return std::string(buffer, result.ptr);
    }
    case Type::String:
      return s_;
  }
  return {};
}

bool isTruthy(const Value& value) {
  switch (value.type()) {
    case Value::Type::Empty:
      return false;
    case Value::Type::Bool:
      return value.asBool();
    case Value::Type::Int:
      return value.asInt() != 0;
    case Value::Type::Double:
      return value.asDouble() != 0.0;
    case Value::Type::String: {
      const std::string& s = value.asString();
      return !s.empty() && s != "false" && s != "0";
    }
  }
  return false;
}

}  // namespace laserbt::bt::script
