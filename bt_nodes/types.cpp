#include "bt_nodes/types.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <mutex>
#include <shared_mutex>
#include <unordered_map>
#include <vector>

namespace laserbt::bt {
namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() &&
         (s.front() == ' ' || s.front() == '\t' || s.front() == '\n' || s.front() == '\r')) {
    s.remove_prefix(1);
  }
  while (!s.empty() &&
         (s.back() == ' ' || s.back() == '\t' || s.back() == '\n' || s.back() == '\r')) {
    s.remove_suffix(1);
  }
  return s;
}

[[noreturn]] void fail(std::string_view s, const char* type) {
  throw std::invalid_argument("'" + std::string(s) + "' is not a valid " + type);
}

template <class Int>
Int parseInteger(std::string_view text, const char* type) {
  const std::string_view s = trim(text);
  std::string_view digits = s;
  if (!digits.empty() && digits.front() == '+') digits.remove_prefix(1);
  Int value{};
  const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), value);
  if (digits.empty() || ec != std::errc() || end != digits.data() + digits.size()) fail(text, type);
  return value;
}

std::vector<double> parseNumbers(std::string_view text, const char* type) {
  std::vector<double> out;
  std::string_view rest = text;
  while (true) {
    const auto sep = rest.find_first_of(";,");
    const std::string_view item = rest.substr(0, sep);
    try {
      out.push_back(Convert<double>::fromString(item));
    } catch (const std::invalid_argument&) {
      fail(text, type);
    }
    if (sep == std::string_view::npos) break;
    rest.remove_prefix(sep + 1);
  }
  return out;
}

struct TypeRegistry {
  std::shared_mutex mutex;
  std::unordered_map<std::type_index, const TypeInfo*> by_type;
  TypeRegistry() {
    for (const TypeInfo* t :
         {&typeInfo<bool>(), &typeInfo<int>(), &typeInfo<std::int64_t>(), &typeInfo<double>(),
          &typeInfo<std::string>(), &typeInfo<Vector3>(), &typeInfo<Pose>()}) {
      by_type.emplace(t->type, t);
    }
  }
};

TypeRegistry& registry() {
  static TypeRegistry r;
  return r;
}

}  // namespace

bool Convert<bool>::fromString(std::string_view text) {
  const std::string_view s = trim(text);
  if (s == "true" || s == "True" || s == "TRUE" || s == "1") return true;
  if (s == "false" || s == "False" || s == "FALSE" || s == "0") return false;
  fail(text, "bool (true or false)");
}

int Convert<int>::fromString(std::string_view s) { return parseInteger<int>(s, "int"); }

std::int64_t Convert<std::int64_t>::fromString(std::string_view s) {
  return parseInteger<std::int64_t>(s, "int64");
}

double Convert<double>::fromString(std::string_view text) {
  std::string_view s = trim(text);
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  double value = 0.0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
  if (s.empty() || ec != std::errc() || end != s.data() + s.size() || !std::isfinite(value)) {
    fail(text, "double");
  }
  return value;
}

std::string Convert<double>::toString(double v) {
  char buf[64];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof(buf), v);
  return ec == std::errc() ? std::string(buf, end) : std::to_string(v);
}

Vector3 Convert<Vector3>::fromString(std::string_view s) {
  const auto v = parseNumbers(s, "Vector3 (x;y;z)");
  if (v.size() != 3) fail(s, "Vector3 (x;y;z)");
  return {v[0], v[1], v[2]};
}

std::string Convert<Vector3>::toString(const Vector3& v) {
  return Convert<double>::toString(v.x) + ";" + Convert<double>::toString(v.y) + ";" +
         Convert<double>::toString(v.z);
}

Pose Convert<Pose>::fromString(std::string_view s) {
  const char* type = "Pose (x;y;z, x;y;z;roll;pitch;yaw or x;y;z;qw;qx;qy;qz)";
  const auto v = parseNumbers(s, type);
  Pose p;
  p.position = {v.at(0), v.size() > 1 ? v[1] : 0.0, v.size() > 2 ? v[2] : 0.0};
  if (v.size() == 3) return p;
  if (v.size() == 6) {
    const double cr = std::cos(v[3] / 2), sr = std::sin(v[3] / 2);
    const double cp = std::cos(v[4] / 2), sp = std::sin(v[4] / 2);
    const double cy = std::cos(v[5] / 2), sy = std::sin(v[5] / 2);
    p.qw = cr * cp * cy + sr * sp * sy;
    p.qx = sr * cp * cy - cr * sp * sy;
    p.qy = cr * sp * cy + sr * cp * sy;
    p.qz = cr * cp * sy - sr * sp * cy;
    return p;
  }
  if (v.size() == 7) {
    const double n = std::sqrt(v[3] * v[3] + v[4] * v[4] + v[5] * v[5] + v[6] * v[6]);
    if (n < 1e-9) fail(s, "Pose (the quaternion has zero length)");
    p.qw = v[3] / n;
    p.qx = v[4] / n;
    p.qy = v[5] / n;
    p.qz = v[6] / n;
    return p;
  }
  fail(s, type);
}

std::string Convert<Pose>::toString(const Pose& p) {
  return Convert<Vector3>::toString(p.position) + ";" + Convert<double>::toString(p.qw) + ";" +
         Convert<double>::toString(p.qx) + ";" + Convert<double>::toString(p.qy) + ";" +
         Convert<double>::toString(p.qz);
}

template <>
const TypeInfo& typeInfo<AnyType>() {
  static const TypeInfo info{
      "any", std::type_index(typeid(AnyType)),
      [](std::string_view s) -> std::any { return std::string(s); },
      [](const std::any& a) -> std::string { return formatAny(a).value_or("<value>"); }, true};
  return info;
}

void registerTypeInfo(const TypeInfo& info) {
  auto& r = registry();
  std::unique_lock lock(r.mutex);
  r.by_type[info.type] = &info;
}

const TypeInfo* findTypeInfo(std::type_index type) {
  auto& r = registry();
  std::shared_lock lock(r.mutex);
  const auto it = r.by_type.find(type);
  return it == r.by_type.end() ? nullptr : it->second;
}

std::optional<std::string> formatAny(const std::any& value) {
  if (!value.has_value()) return std::nullopt;
  if (const TypeInfo* info = findTypeInfo(std::type_index(value.type())))
    return info->format(value);
  return std::nullopt;
}

namespace detail {

std::optional<double> anyAsNumber(const std::any& value) {
  if (const double* d = std::any_cast<double>(&value)) return *d;
  if (const int* i = std::any_cast<int>(&value)) return *i;
  if (const std::int64_t* l = std::any_cast<std::int64_t>(&value)) return static_cast<double>(*l);
  if (const bool* b = std::any_cast<bool>(&value)) return *b ? 1.0 : 0.0;
  return std::nullopt;
}

std::optional<bool> anyAsBool(const std::any& value) {
  if (const bool* b = std::any_cast<bool>(&value)) return *b;
  if (const int* i = std::any_cast<int>(&value)) {
    if (*i == 0 || *i == 1) return *i == 1;
  }
  if (const std::int64_t* l = std::any_cast<std::int64_t>(&value)) {
    if (*l == 0 || *l == 1) return *l == 1;
  }
  return std::nullopt;
}

std::string anyTypeName(const std::any& value) {
  if (!value.has_value()) return "empty";
  if (const TypeInfo* info = findTypeInfo(std::type_index(value.type()))) return info->name;
  return value.type().name();
}

}  // namespace detail
}  // namespace laserbt::bt
