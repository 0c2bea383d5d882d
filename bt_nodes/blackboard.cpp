#include "bt_nodes/blackboard.h"

#include <algorithm>
#include <stdexcept>

namespace laserbt::bt {
namespace {

// Converts value to the declared type, or explains why it cannot.
std::optional<std::any> coerce(std::any value, const TypeInfo& type, std::string* error) {
  if (type.is_any || value.type() == type.type) return value;
  if (const std::string* s = std::any_cast<std::string>(&value)) {
    try {
      return type.parse(*s);
    } catch (const std::invalid_argument& e) {
      if (error) *error = e.what();
      return std::nullopt;
    }
  }
  if (type.type == typeid(std::string)) {
    if (auto text = formatAny(value)) return std::any(*text);
  }
  if (auto number = detail::anyAsNumber(value)) {
    const double d = *number;
    if (type.type == typeid(double)) return std::any(d);
    if (type.type == typeid(int) && static_cast<double>(static_cast<int>(d)) == d) {
      return std::any(static_cast<int>(d));
    }
    if (type.type == typeid(std::int64_t) &&
        static_cast<double>(static_cast<std::int64_t>(d)) == d) {
      return std::any(static_cast<std::int64_t>(d));
    }
    if (type.type == typeid(bool) && (d == 0.0 || d == 1.0)) return std::any(d == 1.0);
  }
  if (error) {
    *error = "a value of type " + detail::anyTypeName(value) +
             " cannot be stored in an entry of type " + type.name;
  }
  return std::nullopt;
}

}  // namespace

bool Entry::setAny(std::any value, std::string* error) {
  auto converted = coerce(std::move(value), *type_, error);
  if (!converted) return false;
  std::lock_guard lock(mutex_);
  value_ = std::move(*converted);
  ++sequence_;
  return true;
}

Blackboard::Ptr Blackboard::create(Ptr parent) { return Ptr(new Blackboard(std::move(parent))); }

void Blackboard::addRemapping(std::string internal_key, std::string parent_key) {
  std::unique_lock lock(mutex_);
  remapping_[std::move(internal_key)] = std::move(parent_key);
}

void Blackboard::enableAutoRemapping(bool enable) {
  std::unique_lock lock(mutex_);
  autoremap_ = enable;
}

Blackboard& Blackboard::root() {
  Blackboard* b = this;
  while (b->parent_) b = b->parent_.get();
  return *b;
}

std::pair<const Blackboard*, std::string> Blackboard::resolve(std::string_view key) const {
  if (!key.empty() && key.front() == '@') {
    const Blackboard* b = this;
    while (b->parent_) b = b->parent_.get();
    return {b, std::string(key.substr(1))};
  }
  std::shared_lock lock(mutex_);
  const std::string k(key);
  if (entries_.count(k) || !parent_) return {this, k};
  if (const auto it = remapping_.find(k); it != remapping_.end()) {
    const std::string target = it->second;
    lock.unlock();
    return parent_->resolve(target);
  }
  if (autoremap_) {
    lock.unlock();
    return parent_->resolve(k);
  }
  return {this, k};
}

Entry* Blackboard::getEntry(std::string_view key) const {
  const auto [scope, k] = resolve(key);
  std::shared_lock lock(scope->mutex_);
  const auto it = scope->entries_.find(k);
  return it == scope->entries_.end() ? nullptr : it->second.get();
}

Entry& Blackboard::getOrCreateEntry(std::string_view key, const TypeInfo& type) {
  const auto [const_scope, k] = resolve(key);
  auto* scope = const_cast<Blackboard*>(const_scope);  // resolve() only walks; this owns the scope
  std::unique_lock lock(scope->mutex_);
  auto& slot = scope->entries_[k];
  if (!slot) {
    slot = std::make_unique<Entry>(&type);
  } else if (!type.is_any && !slot->type().is_any && slot->type().type != type.type) {
    throw std::logic_error("blackboard key '" + std::string(key) + "' has type " +
                           slot->type().name + ", not " + type.name);
  }
  return *slot;
}

std::vector<std::string> Blackboard::localKeys() const {
  std::shared_lock lock(mutex_);
  std::vector<std::string> keys;
  keys.reserve(entries_.size());
  for (const auto& [k, e] : entries_) keys.push_back(k);
  std::sort(keys.begin(), keys.end());
  return keys;
}

}  // namespace laserbt::bt
