#pragma once
// Helpers shared by the laser nodes: reaching the robot, reading typed ports with errors that
// name the node and the port, freshness of the spot, load-time rules for port literals, and
// conversions between the engine's Vector3 and Eigen.
//
// Setup mistakes (no robot, a port that cannot be read) throw bt::NodeError, whose what() starts
// with the node path; normal-operation outcomes (no fresh spot) are values.

#include <Eigen/Core>

#include <any>
#include <cstdint>
#include <functional>
#include <initializer_list>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>

#include "bt_nodes/laser/robot_context.h"
#include "bt_nodes/node_registry.h"
#include "bt_nodes/tree_node.h"
#include "bt_nodes/types.h"
#include "core/clock.h"
#include "perception/spot_observation.h"

namespace laserbt::laser {

/// Registers node class T, built as T(bt::NodeConfig, RobotContext*) (the context may be null:
/// the node must build and fail only when ticked). Kind and child counts follow T's base class
/// as in NodeRegistry::registerNode; ports from T::providedPorts().
template <class T>
void registerContextNode(bt::NodeRegistry& registry, std::string id, std::string description,
                         RobotContext* context,
                         std::function<std::string(const bt::StaticNode&)> check = {});

/// The parts of registerSpotNodes (spot_nodes.cpp) that live in button_nodes.cpp (OnButton) and
/// gripper_nodes.cpp (gripper conditions, UserFeedback, SetSpeedScale).
void registerButtonNodes(bt::NodeRegistry& registry, RobotContext* context);
void registerGripperNodes(bt::NodeRegistry& registry, RobotContext* context);

/// The context a node runs on. Throws bt::NodeError "<path>: needs a robot (run it with laserbt
/// run / test-tree)" when `context` is null (trees built for `validate` / `nodes`).
RobotContext& requireContext(RobotContext* context, const bt::TreeNode& node);

/// Reads an input port as T. Throws bt::NodeError "<path>: port 'NAME' ..." (the engine's reason:
/// not set, a blackboard key without a value, a value that does not convert).
template <class T>
T requireInput(const bt::TreeNode& node, std::string_view port) {
  auto value = node.getInput<T>(port);
  if (!value) throw bt::NodeError(node.path(), value.error());
  return std::move(value).value();
}

/// Reads a double port holding a time or a length and checks it: finite and > 0 (`positive`)
/// or >= 0. Throws bt::NodeError naming the port and the value otherwise. Units are the port's
/// ([s] or [m]).
double requirePositive(const bt::TreeNode& node, std::string_view port);
double requireNonNegative(const bt::TreeNode& node, std::string_view port);

/// Writes an output port; an output left unbound (no `{key}` given and no default key) is not
/// an error. Throws bt::NodeError when the bound entry refuses the value (type clash).
template <class T>
void writeOutput(bt::TreeNode& node, std::string_view port, T value) {
  const bt::PortBinding* b = node.port(port);
  if (!b || !b->entry) return;
  if (auto s = node.setOutput(port, std::move(value)); !s)
    throw bt::NodeError(node.path(), s.error());
}

/// True when `obs` is a present spot acquired at most `max_age_s` [s] before `now` (stamps on
/// the context clock). A frozen camera keeps an old stamp, so its last spot is not fresh. A
/// stamp later than `now` counts as age 0 up to perception::kMaxStampLead, and beyond it as not
/// fresh (a driver stamping with another clock).
bool isFresh(const perception::SpotObservation& obs, Timestamp now, double max_age_s);

/// The newest observation when it is a fresh present spot, else nullopt.
std::optional<perception::SpotObservation> freshSpot(const RobotContext& context, double max_age_s);

/// Hands each camera observation to a node's tracker once (by sequence number), so a tracker
/// fed from a fast tick does not count one frame many times, and notices when its node was not
/// ticked for a while (a Sequence ran a motion meanwhile), so the node can start over.
class ObservationCursor {
 public:
  struct Step {
    Timestamp now{0};  ///< context clock at this tick
    /// The newest observation when it is a fresh present spot (new or seen before), else empty.
    std::optional<perception::SpotObservation> spot;
    bool is_new = false;  ///< `spot` was not handed out before
    bool gap = false;     ///< the previous tick was more than max_gap_s ago (or never)
    /// The newest observation's retraction count (perception::SpotObservation::retractions),
    /// fresh or not, and whether it changed since the previous tick: the spot followed until
    /// now was a steady light, so a dwell on it must start again.
    std::uint32_t retractions = 0;
    bool retracted = false;
    /// When to feed a tracker: the new spot's acquisition stamp, else `now`.
    Timestamp feedTime() const { return spot && is_new ? spot->stamp : now; }
  };
  /// One tick's view. `max_age_s` [s]: freshness (isFresh); `max_gap_s` [s]: see Step::gap.
  Step next(const RobotContext& context, double max_age_s, double max_gap_s);
  /// Forget what was handed out (the next fresh spot counts as new).
  void reset();

 private:
  std::optional<std::uint64_t> last_sequence_;
  std::optional<Timestamp> last_tick_;
  std::optional<std::uint32_t> last_retractions_;
};

// ---- conversions ----
inline Eigen::Vector3d toEigen(const bt::Vector3& v) { return {v.x, v.y, v.z}; }
inline bt::Vector3 toVector3(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

// ---- load-time rules for literals (use with bt::checked(port, rule)) ----
// Each returns "" when the parsed literal is fine, else a reason naming the value.
std::string positiveDouble(const std::any& value);     ///< finite and > 0
std::string nonNegativeDouble(const std::any& value);  ///< finite and >= 0
std::string unitFraction(const std::any& value);       ///< in [0, 1]
std::string openUnitFraction(const std::any& value);   ///< in (0, 1]
std::string finiteVector3(const std::any& value);      ///< every component finite
/// For string choices: "" when `value` holds one of `names`, else "must be a|b|c, not 'x'".
/// Wrap in a capture-less lambda to get a rule: [](const std::any& v) { return oneOf(v, {...}); }
std::string oneOf(const std::any& value, std::initializer_list<std::string_view> names);
/// The same test for a value read at tick time: throws bt::NodeError naming the port.
void requireOneOf(const bt::TreeNode& node, std::string_view port, const std::string& value,
                  std::initializer_list<std::string_view> names);

// ---- templates ----

template <class T>
void registerContextNode(bt::NodeRegistry& registry, std::string id, std::string description,
                         RobotContext* context,
                         std::function<std::string(const bt::StaticNode&)> check) {
  bt::NodeManifest m;
  m.id = std::move(id);
  if constexpr (std::is_base_of_v<bt::ControlNode, T>) {
    m.kind = bt::NodeKind::Control;
    m.min_children = 1;
    m.max_children = -1;
  } else if constexpr (std::is_base_of_v<bt::DecoratorNode, T>) {
    m.kind = bt::NodeKind::Decorator;
    m.min_children = m.max_children = 1;
  } else if constexpr (std::is_base_of_v<bt::ConditionNode, T>) {
    m.kind = bt::NodeKind::Condition;
  } else {
    static_assert(std::is_base_of_v<bt::ActionNodeBase, T>, "T must derive from a node class");
    m.kind = bt::NodeKind::Action;
  }
  m.ports = T::providedPorts();
  m.description = std::move(description);
  m.check = std::move(check);
  registry.registerBuilder(std::move(m),
                           [context](bt::NodeConfig config) -> std::unique_ptr<bt::TreeNode> {
                             return std::make_unique<T>(std::move(config), context);
                           });
}

}  // namespace laserbt::laser
