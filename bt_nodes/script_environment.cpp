#include "bt_nodes/script_environment.h"

#include <stdexcept>

namespace laserbt::bt {

std::optional<script::Value> toScriptValue(const std::any& value) {
  if (!value.has_value()) return script::Value{};
  if (const bool* b = std::any_cast<bool>(&value)) return script::Value(*b);
  if (const std::int64_t* l = std::any_cast<std::int64_t>(&value)) return script::Value(*l);
  if (const int* i = std::any_cast<int>(&value))
    return script::Value(static_cast<std::int64_t>(*i));
  if (const double* d = std::any_cast<double>(&value)) return script::Value(*d);
  if (const std::string* s = std::any_cast<std::string>(&value)) return script::Value(*s);
  if (auto text = formatAny(value)) return script::Value(std::move(*text));
  return std::nullopt;
}

std::any fromScriptValue(const script::Value& value) {
  switch (value.type()) {
    case script::Value::Type::Empty:
      return {};
    case script::Value::Type::Bool:
      return value.asBool();
    case script::Value::Type::Int:
      return static_cast<std::int64_t>(value.asInt());
    case script::Value::Type::Double:
      return value.asDouble();
    case script::Value::Type::String:
      return value.asString();
  }
  return {};
}

Entry* EntryCache::find(const Blackboard& blackboard, std::string_view name) {
  for (const auto& [key, entry] : items_) {
    if (key == name) return entry;
  }
  Entry* e = blackboard.getEntry(name);
  if (e) items_.emplace_back(std::string(name), e);  // a missing key may appear later: not cached
  return e;
}

std::optional<script::Value> BlackboardEnvironment::read(std::string_view name) const {
  const Entry* e = entry(name);
  if (!e) return std::nullopt;
  return e->withValue([](const std::any& v) { return toScriptValue(v); });
}

std::optional<std::string> BlackboardEnvironment::write(std::string_view name,
                                                        const script::Value& value, bool create) {
  Entry* e = entry(name);
  if (!e) {
    if (!create)
      return "variable '" + std::string(name) + "' does not exist; use ':=' to create it";
    e = &blackboard_.getOrCreateEntry(name, typeInfo<AnyType>());
  }
  std::string error;
  if (!e->setAny(fromScriptValue(value), &error)) {
    return "cannot assign to '" + std::string(name) + "': " + error;
  }
  return std::nullopt;
}

script::Value evaluateOrThrow(const script::Script& s, Blackboard& blackboard, EntryCache* cache) {
  BlackboardEnvironment env(blackboard, cache);
  auto result = s.evaluate(env);
  if (auto* error = std::get_if<script::EvalError>(&result)) {
    throw std::runtime_error("script '" + s.source() + "': " + error->message);
  }
  return std::get<script::Value>(std::move(result));
}

}  // namespace laserbt::bt
