#pragma once
// The scripts a node may carry as XML attributes (BehaviorTree.CPP v4 pre/post conditions).

#include <array>
#include <optional>
#include <string_view>

#include "bt_nodes/script/script.h"
#include "bt_nodes/script_environment.h"

namespace laserbt::bt {

enum class Hook { FailureIf, SuccessIf, SkipIf, While, OnSuccess, OnFailure, OnHalted, Post };
inline constexpr std::array<std::string_view, 8> kHookAttributes = {
    "_failureIf", "_successIf", "_skipIf",   "_while",
    "_onSuccess", "_onFailure", "_onHalted", "_post"};

struct ScriptHooks {
  std::array<std::optional<script::Script>, 8> scripts;
  mutable EntryCache cache;  ///< shared by the hooks of one node
  const std::optional<script::Script>& operator[](Hook h) const {
    return scripts[static_cast<int>(h)];
  }
  std::optional<script::Script>& operator[](Hook h) { return scripts[static_cast<int>(h)]; }
};

/// Index of a hook attribute name, or nullopt.
inline std::optional<Hook> hookFromAttribute(std::string_view attribute) {
  for (std::size_t i = 0; i < kHookAttributes.size(); ++i) {
    if (kHookAttributes[i] == attribute) return static_cast<Hook>(i);
  }
  return std::nullopt;
}

}  // namespace laserbt::bt
