#pragma once
// Scripts see the blackboard of the node that runs them through this adapter.

#include <any>
#include <optional>

#include "bt_nodes/blackboard.h"
#include "bt_nodes/script/script.h"

namespace laserbt::bt {

class BlackboardEnvironment final : public script::Environment {
 public:
  explicit BlackboardEnvironment(Blackboard& blackboard) : blackboard_(blackboard) {}
  std::optional<script::Value> read(std::string_view name) const override;
  std::optional<std::string> write(std::string_view name, const script::Value& value,
                                   bool create) override;

 private:
  Blackboard& blackboard_;
};

/// bool, int, int64, double and string map to script values; other types to their text.
std::optional<script::Value> toScriptValue(const std::any& value);
std::any fromScriptValue(const script::Value& value);

/// Evaluates a parsed script on a blackboard; throws NodeError-free std::runtime_error with the
/// script text on an evaluation error (the caller adds the node path).
script::Value evaluateOrThrow(const script::Script& s, Blackboard& blackboard);

}  // namespace laserbt::bt
