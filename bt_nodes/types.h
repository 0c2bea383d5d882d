#pragma once
// Port and blackboard value types and their text form.
//
// A type is usable in ports when Convert<T> is specialised with a `name`, `fromString` (throws
// std::invalid_argument with the offending text) and `toString`. The engine provides bool, int,
// double, std::string, Vector3 and Pose; domain code adds its own specialisations.

#include <any>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <typeindex>

namespace laserbt::bt {

/// A 3-vector; units and frame are those of the port that carries it. Text: "x;y;z".
struct Vector3 {
  double x = 0.0, y = 0.0, z = 0.0;
  friend bool operator==(const Vector3&, const Vector3&) = default;
};

/// A rigid pose: position and unit quaternion (w, x, y, z).
/// Text: "x;y;z" (identity rotation), "x;y;z;roll;pitch;yaw" (radians, fixed-axis X-Y-Z), or
/// "x;y;z;qw;qx;qy;qz".
struct Pose {
  Vector3 position;
  double qw = 1.0, qx = 0.0, qy = 0.0, qz = 0.0;
  friend bool operator==(const Pose&, const Pose&) = default;
};

template <class T>
struct Convert;  // specialise for each port type

template <>
struct Convert<bool> {
  static constexpr const char* name = "bool";
  static bool fromString(std::string_view s);
  static std::string toString(bool v) { return v ? "true" : "false"; }
};
template <>
struct Convert<int> {
  static constexpr const char* name = "int";
  static int fromString(std::string_view s);
  static std::string toString(int v) { return std::to_string(v); }
};
template <>
struct Convert<std::int64_t> {
  static constexpr const char* name = "int64";
  static std::int64_t fromString(std::string_view s);
  static std::string toString(std::int64_t v) { return std::to_string(v); }
};
template <>
struct Convert<double> {
  static constexpr const char* name = "double";
  static double fromString(std::string_view s);
  static std::string toString(double v);
};
template <>
struct Convert<std::string> {
  static constexpr const char* name = "string";
  static std::string fromString(std::string_view s) { return std::string(s); }
  static std::string toString(const std::string& v) { return v; }
};
template <>
struct Convert<Vector3> {
  static constexpr const char* name = "Vector3";
  static Vector3 fromString(std::string_view s);
  static std::string toString(const Vector3& v);
};
template <>
struct Convert<Pose> {
  static constexpr const char* name = "Pose";
  static Pose fromString(std::string_view s);
  static std::string toString(const Pose& v);
};

/// Marker type for ports that accept a value of any type (stored as written).
struct AnyType {};

/// Run-time description of a port type.
struct TypeInfo {
  std::string name;                        ///< as shown in the node model and in messages
  std::type_index type;                    ///< the C++ type held in std::any
  std::any (*parse)(std::string_view);     ///< throws std::invalid_argument
  std::string (*format)(const std::any&);  ///< value must hold `type`
  bool is_any = false;                     ///< accepts every type
};

template <class T>
const TypeInfo& typeInfo() {
  static const TypeInfo info{
      Convert<T>::name, std::type_index(typeid(T)),
      [](std::string_view s) -> std::any { return Convert<T>::fromString(s); },
      [](const std::any& a) -> std::string {
        return Convert<T>::toString(std::any_cast<const T&>(a));
      },
      false};
  return info;
}
template <>
const TypeInfo& typeInfo<AnyType>();

/// Text of a value whose C++ type is one of the engine's types (or any type with a
/// TypeInfo registered via registerTypeInfo). Empty optional when unknown.
std::optional<std::string> formatAny(const std::any& value);
/// Makes formatAny and the blackboard's text conversions aware of a domain type.
void registerTypeInfo(const TypeInfo& info);
const TypeInfo* findTypeInfo(std::type_index type);

/// Converts a stored value to T: same type; text parsed with Convert<T>; numbers and bools
/// converted when no precision is lost; any value to std::string via its text form.
/// Error message names both types.
template <class T>
std::optional<T> convertAny(const std::any& value, std::string* error = nullptr);

// ---- implementation of convertAny ----
namespace detail {
std::optional<double> anyAsNumber(const std::any& value);
std::optional<bool> anyAsBool(const std::any& value);
std::string anyTypeName(const std::any& value);
}  // namespace detail

template <class T>
std::optional<T> convertAny(const std::any& value, std::string* error) {
  if (const T* v = std::any_cast<T>(&value)) return *v;
  if (const std::string* s = std::any_cast<std::string>(&value)) {
    try {
      return Convert<T>::fromString(*s);
    } catch (const std::invalid_argument& e) {
      if (error) *error = e.what();
      return std::nullopt;
    }
  }
  if constexpr (std::is_same_v<T, std::string>) {
    if (auto text = formatAny(value)) return *text;
  } else if constexpr (std::is_same_v<T, bool>) {
    if (auto b = detail::anyAsBool(value)) return *b;
  } else if constexpr (std::is_arithmetic_v<T>) {
    if (auto d = detail::anyAsNumber(value)) {
      if constexpr (std::is_integral_v<T>) {
        const T i = static_cast<T>(*d);
        if (static_cast<double>(i) == *d) return i;
      } else {
        return static_cast<T>(*d);
      }
    }
  }
  if (error) {
    *error = "cannot convert a value of type " + detail::anyTypeName(value) + " to " +
             std::string(Convert<T>::name);
  }
  return std::nullopt;
}

}  // namespace laserbt::bt
