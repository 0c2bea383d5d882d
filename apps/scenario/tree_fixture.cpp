#include "apps/scenario/tree_fixture.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <map>
#include <set>
#include <sstream>

#include "apps/daemon/daemon.h"
#include "apps/scenario/world_queries.h"
#include "apps/sim/sim_session.h"
#include "perception/keyboard_layout.h"

namespace laserbt::apps::scenario {
namespace {

namespace world = drivers::sim::world;
using Type = ScenarioStep::Type;

std::string fmt(double v, int precision = 3) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(precision) << v;
  return s.str();
}

/// What a <mark> remembers.
struct Mark {
  Timestamp time{0};
  Eigen::Isometry3d X_BaseTool = Eigen::Isometry3d::Identity();
  double yaw = 0.0;                ///< accumulated tool yaw [rad]
  std::vector<double> object_yaw;  ///< accumulated yaw of each object about base z [rad]
};

bool matches(const daemon::NodeStatusInfo& n, const std::string& ref) {
  if (n.path == ref || n.id == ref) return true;
  const auto slash = n.path.rfind('/');
  return slash != std::string::npos && n.path.compare(slash + 1, std::string::npos, ref) == 0;
}

}  // namespace

struct TreeFixture::Impl {
  FixtureOptions options;
  std::unique_ptr<sim::SimSession> session;
  std::vector<daemon::NodeStatusInfo> nodes;  // as loaded (paths and IDs)
  Timestamp start{0};
  Timestamp step_start{0};
  Eigen::Isometry3d tool = Eigen::Isometry3d::Identity();
  double yaw = 0.0;
  std::vector<Eigen::Isometry3d> object_pose;  // last seen, per object
  std::vector<double> object_yaw;              // accumulated about base z [rad], per object
  std::set<std::string> ran;
  std::map<std::string, Mark> marks;
  std::vector<Measurement> measurements;
  /// The layout the tree sees: button centres come from it (a caregiver's new button may lie
  /// beyond the sheet the world prints; the spot then lands on the table where it is).
  perception::KeyboardLayout layout;

  // ---- observation of the world after every control period ----
  void monitor() {
    if (!session) return;
    const Eigen::Isometry3d now_tool = toolPose();
    // Accumulate the rotation about the tool's own z axis (what the yaw buttons turn).
    const Eigen::Matrix3d R_rel = tool.linear().transpose() * now_tool.linear();
    yaw += std::atan2(R_rel(1, 0), R_rel(0, 0));
    tool = now_tool;
    world::SimObjects& objects = session->world().objects();
    object_pose.resize(objects.size(), Eigen::Isometry3d::Identity());
    if (object_yaw.size() != objects.size()) {
      object_yaw.assign(objects.size(), 0.0);
      for (std::size_t i = 0; i < objects.size(); ++i)
        object_pose[i] = objects.pose(static_cast<int>(i));
    }
    for (std::size_t i = 0; i < objects.size(); ++i) {
      const Eigen::Isometry3d X = objects.pose(static_cast<int>(i));
      const Eigen::Matrix3d R = object_pose[i].linear().transpose() * X.linear();
      // Rotation about base z, expressed through the object's own frame (upright objects).
      const Eigen::Vector3d w = Eigen::AngleAxisd(R).angle() * Eigen::AngleAxisd(R).axis();
      object_yaw[i] += (object_pose[i].linear() * w).z();
      object_pose[i] = X;
    }
    const daemon::DaemonStatus st = session->daemon().status();
    for (const auto& n : st.nodes) {
      // RUNNING or SUCCESS: it acted. A node seen only failing (a button waiting for its
      // dwell, a motion refused at its start) did not run.
      if (n.status == bt::NodeStatus::Running || n.status == bt::NodeStatus::Success) {
        ran.insert(n.path);
      }
    }
    if (options.control_step) options.control_step(*session);
  }

  Eigen::Isometry3d toolPose() const { return session->world().armGeometry().X_BaseTool; }

  bool timedOut() const { return toSeconds(session->now() - start) >= options.timeout_s; }
  /// `seconds` bounded by what is left of the timeout [ns].
  Duration budget(double seconds) const {
    const Duration left = fromSeconds(options.timeout_s) - (session->now() - start);
    return std::max(Duration{0}, std::min(fromSeconds(seconds), left));
  }
  void advance(double seconds) {
    const Duration d = budget(seconds);
    if (d > Duration{0}) session->advance(d);
  }
  /// Checks `holds` now and, when `within` > 0, after every control period until it holds.
  bool eventually(const std::function<bool()>& holds, double within) {
    if (holds()) return true;
    if (within <= 0) return false;
    const Duration d = budget(within);
    return d > Duration{0} && session->advanceUntil(holds, d);
  }

  bool known(const std::string& ref) const {
    return std::any_of(nodes.begin(), nodes.end(), [&](const auto& n) { return matches(n, ref); });
  }
  std::string nodeIds() const {
    std::string ids;
    std::set<std::string> seen;
    for (const auto& n : nodes) {
      if (seen.insert(n.id).second) ids += (ids.empty() ? "" : ", ") + n.id;
    }
    return ids;
  }
  std::vector<std::string> ranMatching(const std::string& ref) const {
    std::vector<std::string> out;
    for (const auto& n : nodes) {
      if (matches(n, ref) && ran.count(n.path)) out.push_back(n.path);
    }
    return out;
  }

  // ---- targets ----
  Eigen::Vector3d resolve(const TargetRef& t) const {
    world::SimWorld& w = session->world();
    switch (t.kind) {
      case TargetRef::Kind::kObject: {
        const int i = w.objects().find(t.name);
        if (i < 0) throw std::invalid_argument("no object '" + t.name + "' in the world");
        return objectTop(w.objects(), i) + t.offset;
      }
      case TargetRef::Kind::kButton:
        if (!layout.find(t.name)) {
          throw std::invalid_argument("no button '" + t.name + "' on the keyboard '" + layout.name +
                                      "'");
        }
        return layout.buttonCenterInBase(t.name) + t.offset;
      case TargetRef::Kind::kPoint:
        break;
    }
    return t.point + t.offset;
  }

  void turnAndRest(const world::UserTarget& target, double rest_s) {
    world::SimWorld& w = session->world();
    const Timestamp now = session->now();
    w.user().turnTo(target, now);
    advance(toSeconds(w.user().turnEnd() - now) + rest_s);
  }

  bool armAtRest() const {
    drivers::JointState js;
    session->world().arm().readState(js);
    return std::all_of(js.velocity.begin(), js.velocity.end(),
                       [](double v) { return std::abs(v) <= 2e-3; });
  }

  void runStep(const ScenarioStep& s, StepOutcome& out) {
    world::SimWorld& w = session->world();
    if ((s.type == Type::kExpectMoved || s.type == Type::kExpectTurned ||
         (s.type == Type::kExpectNear && !s.since.empty())) &&
        !marks.count(s.since)) {
      out.passed = false;
      out.message = "no mark '" + s.since + "' was set before this step";
      return;
    }
    switch (s.type) {
      case Type::kPoint: {
        const world::UserTarget target = world::UserTarget::toward(resolve(s.target));
        turnAndRest(target, s.duration_s);
        const world::LaserHit hit = w.laserHit();
        out.message = hit.spot() ? "spot at (" + fmt(hit.point.x()) + ", " + fmt(hit.point.y()) +
                                       ", " + fmt(hit.point.z()) + ")"
                                 : "no spot (the laser meets no surface)";
        return;
      }
      case Type::kLookAway:
        turnAndRest(world::UserTarget::lookAway(), s.duration_s);
        return;
      case Type::kOffTable:
        turnAndRest(world::UserTarget::offTable(), s.duration_s);
        return;
      case Type::kWait:
        advance(s.duration_s);
        return;
      case Type::kFreezeCamera:
        w.camera().freeze(true);
        return;
      case Type::kUnfreezeCamera:
        w.camera().freeze(false);
        return;
      case Type::kDaemon: {
        daemon::Daemon& d = session->daemon();
        const daemon::ActionResult r = s.command == "start"  ? d.start()
                                       : s.command == "stop" ? d.stop()
                                       : s.command == "halt" ? d.halt()
                                                             : d.reset();
        out.passed = r.ok;
        out.message = r.message;
        return;
      }
      case Type::kMark:
        marks[s.name] = Mark{session->now(), tool, yaw, object_yaw};
        return;
      case Type::kExpectNear:
        return expectNear(s, out);
      case Type::kExpectGripper:
        return expectGripper(s, out);
      case Type::kExpectInside:
        return expectInside(s, out);
      case Type::kExpectStill:
        return expectStill(s, out);
      case Type::kExpectMoved: {
        const Mark m = marks.at(s.since);
        double along = 0;
        auto holds = [&] {
          along = (tool.translation() - m.X_BaseTool.translation()).dot(s.direction);
          return (!s.min || along >= *s.min) && (!s.max || along <= *s.max);
        };
        out.passed = eventually(holds, s.within_s);
        out.message = "moved " + fmt(along) + " m along the direction since '" + s.since + "'";
        return;
      }
      case Type::kExpectTurned: {
        const Mark m = marks.at(s.since);
        const int object = s.object.empty() ? -1 : w.objects().find(s.object);
        if (!s.object.empty() && object < 0) {
          out.passed = false;
          out.message = "no object '" + s.object + "' in the world";
          return;
        }
        const auto i = static_cast<std::size_t>(object);
        double turned = 0;
        auto holds = [&] {
          turned = object < 0 ? yaw - m.yaw : object_yaw[i] - m.object_yaw[i];
          return (!s.min || turned >= *s.min) && (!s.max || turned <= *s.max);
        };
        out.passed = eventually(holds, s.within_s);
        out.message = "turned " + fmt(turned) + " rad about " +
                      (object < 0 ? std::string("the tool z axis") : "base z (" + s.object + ")") +
                      " since '" + s.since + "'";
        return;
      }
      case Type::kExpectRan:
      case Type::kExpectNeverRan: {
        if (!known(s.node)) {
          out.passed = false;
          out.message = "no node of the tree matches '" + s.node + "'; node IDs: " + nodeIds();
          return;
        }
        const auto r = ranMatching(s.node);
        out.passed = (s.type == Type::kExpectRan) == !r.empty();
        out.message =
            r.empty() ? "no node matching '" + s.node + "' has run"
                      : "ran: " + r.front() +
                            (r.size() > 1 ? " (+" + std::to_string(r.size() - 1) + " more)" : "");
        return;
      }
      case Type::kExpectError:
      case Type::kExpectNoError:
        return expectError(s, out);
      case Type::kExpectSpot: {
        perception::SpotObservation obs;
        auto holds = [&] {
          obs = session->daemon().status().observation;
          const bool fresh = obs.status == perception::SpotStatus::kPresent &&
                             session->now() - obs.stamp <= std::chrono::milliseconds(200);
          return fresh == s.visible;
        };
        out.passed = eventually(holds, s.within_s);
        out.message = obs.status == perception::SpotStatus::kPresent
                          ? "spot at (" + fmt(obs.point.x()) + ", " + fmt(obs.point.y()) + ", " +
                                fmt(obs.point.z()) + "), " +
                                fmt(toSeconds(session->now() - obs.stamp), 2) + " s old"
                          : "no spot in the newest observation";
        return;
      }
      case Type::kExpectMode: {
        std::string mode;
        auto holds = [&] {
          mode = daemon::toString(session->daemon().status().mode);
          return mode == s.state;
        };
        out.passed = eventually(holds, s.within_s);
        out.message = "daemon " + mode;
        return;
      }
    }
  }

  void expectNear(const ScenarioStep& s, StepOutcome& out) {
    const Timestamp from = s.since.empty() ? step_start : marks.at(s.since).time;
    double distance = 0;
    auto holds = [&] {
      Eigen::Vector3d d = tool.translation() - resolve(s.target);
      if (s.planar) d.z() = 0;
      distance = d.norm();
      return distance <= s.tolerance_m && (!s.settled || armAtRest());
    };
    out.passed = eventually(holds, s.within_s);
    const double elapsed = toSeconds(session->now() - from);
    out.message = "tool " + fmt(distance) + " m from " + s.target.describe() +
                  (out.passed ? " after " + fmt(elapsed, 2) + " s" : "") +
                  (s.settled && !out.passed && distance <= s.tolerance_m ? " (still moving)" : "");
    if (out.passed && !s.name.empty()) {
      measurements.push_back({s.name + ".time", elapsed, "s", s.line});
      measurements.push_back({s.name + ".error", distance * 1e3, "mm", s.line});
    }
  }

  void expectGripper(const ScenarioStep& s, StepOutcome& out) {
    world::SimWorld& w = session->world();
    const double max_opening = w.gripper().info().max_opening;
    drivers::GripperState g;
    int held = -1;
    auto holds = [&] {
      g = w.gripper().state();
      held = w.objects().held();
      if (s.max_opening && g.position > *s.max_opening) return false;
      if (s.state == "open") return !g.holding && g.position >= 0.9 * max_opening;
      if (s.state == "closed") return g.holding || g.position <= 0.1 * max_opening;
      return g.holding && (s.object.empty() || held == w.objects().find(s.object));
    };
    out.passed = eventually(holds, s.within_s);
    out.message = "opening " + fmt(g.position) + " m, " +
                  (g.holding ? "holding " + (held >= 0 ? w.objects().name(held) : std::string("?"))
                             : std::string("not holding"));
  }

  void expectInside(const ScenarioStep& s, StepOutcome& out) {
    world::SimObjects& objects = session->world().objects();
    const int object = objects.find(s.object);
    const int container = objects.find(s.container);
    if (object < 0 || container < 0) {
      out.passed = false;
      out.message = "no object '" + (object < 0 ? s.object : s.container) + "' in the world";
      return;
    }
    std::string why;
    auto holds = [&] {
      if (objects.held() == object) {
        why = s.object + " is still held";
        return false;
      }
      const InsideCheck c = insideCheck(objects, object, container);
      why = s.object + " at (" + fmt(c.p_Container.x()) + ", " + fmt(c.p_Container.y()) + ", " +
            fmt(c.p_Container.z()) + ") in the " + s.container + " frame" +
            (c.inside ? " (inside)" : " (outside)");
      return c.inside;
    };
    out.passed = eventually(holds, s.within_s);
    out.message = why;
  }

  void expectStill(const ScenarioStep& s, StepOutcome& out) {
    advance(s.settle_s);
    const Eigen::Isometry3d ref = tool;
    double worst_m = 0, worst_rad = 0;
    auto track = [&] {
      worst_m = std::max(worst_m, (tool.translation() - ref.translation()).norm());
      worst_rad =
          std::max(worst_rad, Eigen::AngleAxisd(ref.linear().transpose() * tool.linear()).angle());
      return false;
    };
    const Duration d = budget(s.duration_s - s.settle_s);
    if (d > Duration{0}) session->advanceUntil(track, d);
    out.passed = worst_m <= s.tolerance_m && worst_rad <= s.angle_tolerance_rad;
    out.message = "tool moved at most " + fmt(worst_m, 4) + " m and " + fmt(worst_rad, 4) + " rad";
  }

  void expectError(const ScenarioStep& s, StepOutcome& out) {
    std::string found;
    auto holds = [&] {
      for (const auto& e : session->daemon().status().errors) {
        if ((s.kind.empty() || e.kind == s.kind) &&
            e.message.find(s.contains) != std::string::npos) {
          found = e.kind + " error at " + fmt(toSeconds(e.time - start), 2) + " s" +
                  (e.node.empty() ? "" : " in " + e.node) + ": " + e.message;
          return true;
        }
      }
      return false;
    };
    if (s.type == Type::kExpectError) {
      out.passed = eventually(holds, s.within_s);
      out.message = out.passed ? found : "no such error was reported";
    } else {
      out.passed = !holds();
      out.message = out.passed ? "none reported" : found;
    }
  }
};

TreeFixture::TreeFixture(FixtureOptions options) : impl_(std::make_unique<Impl>()) {
  Impl& d = *impl_;
  d.options = std::move(options);
  sim::SimSessionOptions so;
  so.world_file = d.options.world;
  so.tree_file = d.options.tree;
  so.main_tree = d.options.main_tree;
  // No layout given: the one the world prints (as scenario files do), else the paper keyboard.
  std::filesystem::path layout = d.options.layout;
  if (layout.empty()) {
    const std::filesystem::path world_file =
        d.options.world.empty() ? sim::shippedTreesDirectory() / "worlds/reference_world.xml"
                                : d.options.world;
    layout = world::loadWorldFile(world_file.string()).keyboard.layout_path;
  }
  if (layout.empty()) layout = sim::shippedTreesDirectory() / "keyboards/paper_keyboard.xml";
  so.keyboard_layout = layout;
  so.seed = d.options.seed;
  so.run_log = d.options.run_log;
  so.log_stream = d.options.daemon_log;
  so.autostart = true;
  Impl* self = impl_.get();
  so.on_step = [self] { self->monitor(); };
  d.session = std::make_unique<sim::SimSession>(std::move(so));
  d.layout = perception::loadKeyboardLayout(layout.string());
  d.nodes = d.session->daemon().status().nodes;
  d.start = d.session->now();
  d.step_start = d.start;
  d.tool = d.toolPose();
  d.monitor();
}

TreeFixture::~TreeFixture() = default;

StepOutcome TreeFixture::run(const ScenarioStep& step) {
  Impl& d = *impl_;
  StepOutcome out;
  out.line = step.line;
  out.description = step.describe();
  out.start = d.session->now();
  d.step_start = out.start;
  if (d.timedOut()) {
    out.passed = false;
    std::ostringstream t;
    t << d.options.timeout_s;
    out.message = "not run: the scenario's timeout of " + t.str() + " s (simulated) was reached";
  } else {
    d.runStep(step, out);
  }
  out.end = d.session->now();
  return out;
}

namespace {
ScenarioStep pointStep(TargetRef target, double for_s) {
  ScenarioStep s;
  s.type = Type::kPoint;
  s.target = std::move(target);
  s.duration_s = for_s;
  return s;
}
}  // namespace

StepOutcome TreeFixture::point(const std::string& object, double for_s,
                               const Eigen::Vector3d& offset) {
  TargetRef t;
  t.kind = TargetRef::Kind::kObject;
  t.name = object;
  t.offset = offset;
  return run(pointStep(t, for_s));
}
StepOutcome TreeFixture::pointAt(const Eigen::Vector3d& p_Base, double for_s) {
  TargetRef t;
  t.point = p_Base;
  return run(pointStep(t, for_s));
}
StepOutcome TreeFixture::press(const std::string& button, double for_s) {
  TargetRef t;
  t.kind = TargetRef::Kind::kButton;
  t.name = button;
  return run(pointStep(t, for_s));
}
StepOutcome TreeFixture::lookAway(double for_s) {
  ScenarioStep s;
  s.type = Type::kLookAway;
  s.duration_s = for_s;
  return run(s);
}
StepOutcome TreeFixture::offTable(double for_s) {
  ScenarioStep s;
  s.type = Type::kOffTable;
  s.duration_s = for_s;
  return run(s);
}
void TreeFixture::advance(double seconds) { impl_->advance(seconds); }

sim::SimSession& TreeFixture::session() { return *impl_->session; }
Timestamp TreeFixture::now() const { return impl_->session->now(); }
Eigen::Isometry3d TreeFixture::toolPose() const { return impl_->tool; }
double TreeFixture::toolYaw() const { return impl_->yaw; }
bool TreeFixture::ran(const std::string& ref) const { return !impl_->ranMatching(ref).empty(); }
std::vector<std::pair<std::string, std::string>> TreeFixture::nodes() const {
  std::vector<std::pair<std::string, std::string>> out;
  for (const auto& n : impl_->nodes) out.emplace_back(n.path, n.id);
  return out;
}
const std::vector<Measurement>& TreeFixture::measurements() const { return impl_->measurements; }

ScenarioStep near(const std::string& object, double tolerance_m) {
  ScenarioStep s;
  s.type = Type::kExpectNear;
  s.target.kind = TargetRef::Kind::kObject;
  s.target.name = object;
  s.tolerance_m = tolerance_m;
  return s;
}
ScenarioStep nearPoint(const Eigen::Vector3d& p_Base, double tolerance_m) {
  ScenarioStep s;
  s.type = Type::kExpectNear;
  s.target.point = p_Base;
  s.tolerance_m = tolerance_m;
  return s;
}
ScenarioStep gripperIs(const std::string& state, const std::string& object) {
  ScenarioStep s;
  s.type = Type::kExpectGripper;
  s.state = state;
  s.object = object;
  return s;
}
ScenarioStep inside(const std::string& object, const std::string& container) {
  ScenarioStep s;
  s.type = Type::kExpectInside;
  s.object = object;
  s.container = container;
  return s;
}
ScenarioStep still(double for_s, double settle_s) {
  ScenarioStep s;
  s.type = Type::kExpectStill;
  s.duration_s = for_s;
  s.settle_s = settle_s;
  s.tolerance_m = 0.002;
  return s;
}
ScenarioStep neverRan(const std::string& node) {
  ScenarioStep s;
  s.type = Type::kExpectNeverRan;
  s.node = node;
  return s;
}
ScenarioStep ranNode(const std::string& node) {
  ScenarioStep s;
  s.type = Type::kExpectRan;
  s.node = node;
  return s;
}
ScenarioStep mark(const std::string& name) {
  ScenarioStep s;
  s.type = Type::kMark;
  s.name = name;
  return s;
}
ScenarioStep within(ScenarioStep step, double seconds) {
  step.within_s = seconds;
  return step;
}

}  // namespace laserbt::apps::scenario
