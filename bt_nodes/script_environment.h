#pragma once
// Scripts see the blackboard of the node that runs them through this adapter.

#include <any>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "bt_nodes/blackboard.h"
#include "bt_nodes/script/script.h"

namespace laserbt::bt {

/// Remembers which entry each variable of a script refers to, so evaluating it again skips the
/// blackboard's map and its lock. Valid because a blackboard never removes an entry. Used by one
/// thread at a time (the one ticking the node that owns it).
class EntryCache {
 public:
  Entry* find(const Blackboard& blackboard, std::string_view name);

 private:
  std::vector<std::pair<std::string, Entry*>> items_;
};

class BlackboardEnvironment final : public script::Environment {
 public:
  explicit BlackboardEnvironment(Blackboard& blackboard, EntryCache* cache = nullptr)
      : blackboard_(blackboard), cache_(cache) {}
  std::optional<script::Value> read(std::string_view name) const override;
  std::optional<std::string> write(std::string_view name, const script::Value& value,
                                   bool create) override;

 private:
  Entry* entry(std::string_view name) const {
    return cache_ ? cache_->find(blackboard_, name) : blackboard_.getEntry(name);
  }

  Blackboard& blackboard_;
  EntryCache* cache_;
};

/// bool, int, int64, double and string map to script values; other types to their text.
std::optional<script::Value> toScriptValue(const std::any& value);
std::any fromScriptValue(const script::Value& value);

/// Evaluates a parsed script on a blackboard; throws NodeError-free std::runtime_error with the
/// script text on an evaluation error (the caller adds the node path).
script::Value evaluateOrThrow(const script::Script& s, Blackboard& blackboard,
                              EntryCache* cache = nullptr);

}  // namespace laserbt::bt
