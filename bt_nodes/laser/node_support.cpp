#include "bt_nodes/laser/node_support.h"

#include <cmath>

namespace laserbt::laser {

RobotContext& requireContext(RobotContext* context, const bt::TreeNode& node) {
  if (!context) {
    throw bt::NodeError(node.path(), "needs a robot (run it with laserbt run / test-tree)");
  }
  return *context;
}

namespace {

std::string joinChoices(std::initializer_list<std::string_view> names) {
  std::string out;
  for (const std::string_view n : names) {
    if (!out.empty()) out += '|';
    out += n;
  }
  return out;
}

std::string number(double v) { return bt::Convert<double>::toString(v); }

}  // namespace

double requirePositive(const bt::TreeNode& node, std::string_view port) {
  const double v = requireInput<double>(node, port);
  if (!(std::isfinite(v) && v > 0.0)) {
    throw bt::NodeError(node.path(),
                        "port '" + std::string(port) + "' must be > 0, not " + number(v));
  }
  return v;
}

double requireNonNegative(const bt::TreeNode& node, std::string_view port) {
  const double v = requireInput<double>(node, port);
  if (!(std::isfinite(v) && v >= 0.0)) {
    throw bt::NodeError(node.path(),
                        "port '" + std::string(port) + "' must not be negative, not " + number(v));
  }
  return v;
}

bool isFresh(const perception::SpotObservation& obs, Timestamp now, double max_age_s) {
  if (!obs.present || obs.status != perception::SpotStatus::kPresent) return false;
  if (!obs.point.allFinite()) return false;
  if (perception::stampAhead(obs.stamp, now)) return false;  // another clock's stamp
  const double age_s = obs.stamp >= now ? 0.0 : toSeconds(now - obs.stamp);
  return age_s <= max_age_s;
}

std::optional<perception::SpotObservation> freshSpot(const RobotContext& context,
                                                     double max_age_s) {
  perception::SpotObservation obs = context.latestObservation();
  if (!isFresh(obs, context.clock().now(), max_age_s)) return std::nullopt;
  return obs;
}

std::string positiveDouble(const std::any& value) {
  const double* v = std::any_cast<double>(&value);
  if (v && !(std::isfinite(*v) && *v > 0.0)) return "must be > 0, not " + number(*v);
  return {};
}

std::string nonNegativeDouble(const std::any& value) {
  const double* v = std::any_cast<double>(&value);
  if (v && !(std::isfinite(*v) && *v >= 0.0)) return "must not be negative, not " + number(*v);
  return {};
}

std::string unitFraction(const std::any& value) {
  const double* v = std::any_cast<double>(&value);
  if (v && !(*v >= 0.0 && *v <= 1.0)) return "must be in [0, 1], not " + number(*v);
  return {};
}

std::string openUnitFraction(const std::any& value) {
  const double* v = std::any_cast<double>(&value);
  if (v && !(*v > 0.0 && *v <= 1.0)) return "must be in (0, 1], not " + number(*v);
  return {};
}

std::string finiteVector3(const std::any& value) {
  const bt::Vector3* v = std::any_cast<bt::Vector3>(&value);
  if (v && !(std::isfinite(v->x) && std::isfinite(v->y) && std::isfinite(v->z))) {
    return "must be finite, not '" + bt::Convert<bt::Vector3>::toString(*v) + "'";
  }
  return {};
}

std::string oneOf(const std::any& value, std::initializer_list<std::string_view> names) {
  const std::string* s = std::any_cast<std::string>(&value);
  if (!s) return {};
  for (const std::string_view n : names) {
    if (*s == n) return {};
  }
  return "must be " + joinChoices(names) + ", not '" + *s + "'";
}

void requireOneOf(const bt::TreeNode& node, std::string_view port, const std::string& value,
                  std::initializer_list<std::string_view> names) {
  for (const std::string_view n : names) {
    if (value == n) return;
  }
  throw bt::NodeError(node.path(), "port '" + std::string(port) + "' must be " +
                                       joinChoices(names) + ", not '" + value + "'");
}

}  // namespace laserbt::laser

namespace laserbt::laser {

ObservationCursor::Step ObservationCursor::next(const RobotContext& context, double max_age_s,
                                                double max_gap_s) {
  Step step;
  step.now = context.clock().now();
  step.gap = !last_tick_ || toSeconds(step.now - *last_tick_) > max_gap_s;
  last_tick_ = step.now;
  if (step.gap) last_sequence_.reset();
  const perception::SpotObservation obs = context.latestObservation();
  step.retractions = obs.retractions;
  step.retracted = last_retractions_ && *last_retractions_ != obs.retractions;
  last_retractions_ = obs.retractions;
  if (!isFresh(obs, step.now, max_age_s)) return step;
  step.is_new = !last_sequence_ || *last_sequence_ != obs.sequence;
  last_sequence_ = obs.sequence;
  step.spot = obs;
  return step;
}

void ObservationCursor::reset() {
  last_sequence_.reset();
  last_tick_.reset();
  last_retractions_.reset();
}

}  // namespace laserbt::laser
