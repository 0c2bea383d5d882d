#pragma once
// Typed key-value store shared by the nodes of a tree. A SubTree gets a child blackboard whose
// keys are private unless remapped to the parent (explicitly, or all of them with _autoremap).
// Keys starting with '@' always address the root blackboard.
//
// Thread safety: every member function may be called from any thread.

#include <any>
#include <memory>
#include <mutex>
#include <optional>
#include <shared_mutex>
#include <string>
#include <unordered_map>
#include <vector>

#include "bt_nodes/types.h"

namespace laserbt::bt {

/// One blackboard value. Nodes hold Entry pointers resolved at load time, so reading a port
/// costs a lock and a cast, not a lookup.
class Entry {
 public:
  explicit Entry(const TypeInfo* declared_type) : type_(declared_type) {}

  /// Declared type (typeInfo<AnyType>() when untyped).
  const TypeInfo& type() const { return *type_; }

  template <class T>
  std::optional<T> get(std::string* error = nullptr) const {
    std::lock_guard lock(mutex_);
    if (!value_.has_value()) {
      if (error) *error = "the entry has no value yet";
      return std::nullopt;
    }
    return convertAny<T>(value_, error);
  }

  /// Stores value. A typed entry converts text to its type and refuses other types.
  template <class T>
  bool set(T value, std::string* error = nullptr) {
    return setAny(std::any(std::move(value)), error);
  }
  bool setAny(std::any value, std::string* error = nullptr);

  /// Calls f(const std::any&) with the value under the entry's lock (no copy).
  template <class F>
  auto withValue(F&& f) const {
    std::lock_guard lock(mutex_);
    return f(value_);
  }

  std::any getAny() const {
    std::lock_guard lock(mutex_);
    return value_;
  }
  bool hasValue() const {
    std::lock_guard lock(mutex_);
    return value_.has_value();
  }
  /// Incremented on every write; lets readers tell a new value from an old one.
  std::uint64_t sequence() const {
    std::lock_guard lock(mutex_);
    return sequence_;
  }

 private:
  mutable std::mutex mutex_;
  std::any value_;
  const TypeInfo* type_;
  std::uint64_t sequence_ = 0;
};

class Blackboard {
 public:
  using Ptr = std::shared_ptr<Blackboard>;

  /// A root blackboard (no parent) or a SubTree's child scope.
  static Ptr create(Ptr parent = nullptr);

  /// Internal key of this scope that refers to `parent_key` in the parent scope.
  void addRemapping(std::string internal_key, std::string parent_key);
  /// Every key not found locally is looked up (and created) in the parent.
  void enableAutoRemapping(bool enable);

  /// The entry for key, following remapping; nullptr when it does not exist.
  Entry* getEntry(std::string_view key) const;
  /// The entry for key, created with `type` when missing (in the scope the key maps to).
  /// Throws std::logic_error when it exists with a different declared type.
  Entry& getOrCreateEntry(std::string_view key, const TypeInfo& type);

  template <class T>
  void set(std::string_view key, T value) {
    Entry* e = getEntry(key);
    if (!e) e = &getOrCreateEntry(key, typeInfo<AnyType>());
    std::string error;
    if (!e->set(std::move(value), &error)) {
      throw std::invalid_argument("blackboard key '" + std::string(key) + "': " + error);
    }
  }
  template <class T>
  std::optional<T> get(std::string_view key) const {
    const Entry* e = getEntry(key);
    return e ? e->get<T>() : std::nullopt;
  }

  /// Keys defined in this scope itself (not remapped ones), sorted.
  std::vector<std::string> localKeys() const;
  Blackboard* parent() const { return parent_.get(); }
  Blackboard& root();

 private:
  explicit Blackboard(Ptr parent) : parent_(std::move(parent)) {}
  // Where key lives: (scope, key in that scope), following remapping to the parent.
  std::pair<const Blackboard*, std::string> resolve(std::string_view key) const;

  Ptr parent_;
  mutable std::shared_mutex mutex_;
  std::unordered_map<std::string, std::unique_ptr<Entry>> entries_;
  std::unordered_map<std::string, std::string> remapping_;
  bool autoremap_ = false;
};

}  // namespace laserbt::bt
