#include "motion/planner.h"

#include <ompl/base/MotionValidator.h>
#include <ompl/base/PlannerTerminationCondition.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/StateValidityChecker.h>
#include <ompl/base/goals/GoalStates.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/PathSimplifier.h>
#include <ompl/geometric/planners/est/EST.h>
#include <ompl/geometric/planners/kpiece/BKPIECE1.h>
#include <ompl/geometric/planners/kpiece/KPIECE1.h>
#include <ompl/geometric/planners/kpiece/LBKPIECE1.h>
#include <ompl/geometric/planners/prm/PRM.h>
#include <ompl/geometric/planners/rrt/BiTRRT.h>
#include <ompl/geometric/planners/rrt/RRT.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>
#include <ompl/geometric/planners/sbl/SBL.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "motion/ik_solver.h"

namespace ob = ompl::base;
namespace og = ompl::geometric;

namespace laserbt::motion {
namespace {

JointVector toJoints(const ob::State* s) {
  const double* v = s->as<ob::RealVectorStateSpace::StateType>()->values;
  JointVector q;
  for (int i = 0; i < kArmDof; ++i) q[i] = v[i];
  return q;
}

void fromJoints(const JointVector& q, ob::State* s) {
  double* v = s->as<ob::RealVectorStateSpace::StateType>()->values;
  for (int i = 0; i < kArmDof; ++i) v[i] = q[i];
}

std::string format(const char* fmt, double a, double b = 0, double c = 0, double d = 0) {
  char buf[256];
  std::snprintf(buf, sizeof buf, fmt, a, b, c, d);
  return buf;
}

using PlannerFactory = std::function<ob::PlannerPtr(const ob::SpaceInformationPtr&)>;

const std::vector<std::pair<std::string, PlannerFactory>>& plannerFactories() {
  static const std::vector<std::pair<std::string, PlannerFactory>> factories = {
      {"RRTConnect", [](const auto& si) { return std::make_shared<og::RRTConnect>(si); }},
      {"RRT", [](const auto& si) { return std::make_shared<og::RRT>(si); }},
      {"RRTstar", [](const auto& si) { return std::make_shared<og::RRTstar>(si); }},
      {"BiTRRT", [](const auto& si) { return std::make_shared<og::BiTRRT>(si); }},
      {"PRM", [](const auto& si) { return std::make_shared<og::PRM>(si); }},
      {"KPIECE1", [](const auto& si) { return std::make_shared<og::KPIECE1>(si); }},
      {"BKPIECE1", [](const auto& si) { return std::make_shared<og::BKPIECE1>(si); }},
      {"LBKPIECE1", [](const auto& si) { return std::make_shared<og::LBKPIECE1>(si); }},
      {"EST", [](const auto& si) { return std::make_shared<og::EST>(si); }},
      {"SBL", [](const auto& si) { return std::make_shared<og::SBL>(si); }},
  };
  return factories;
}

/// Checks a straight joint motion so that no robot surface point moves more than the
/// resolution between checked states, coarse-to-fine (bisection order) to fail early.
class ResolutionMotionValidator final : public ob::MotionValidator {
 public:
  ResolutionMotionValidator(ob::SpaceInformation* si, const CollisionChecker& checker,
                            const JointVector& reach, double resolution)
      : ob::MotionValidator(si), checker_(checker), reach_(reach), resolution_(resolution) {}

  int steps(const JointVector& a, const JointVector& b) const {
    return std::max(1, static_cast<int>(std::ceil(reach_.dot((b - a).cwiseAbs()) / resolution_)));
  }

  bool valid(const JointVector& a, const JointVector& b) const {
    if (checker_.inCollision(b)) return false;
    const int n = steps(a, b);
    int top = 1;
    while (top * 2 < n) top *= 2;
    for (int stride = top; stride >= 1; stride /= 2) {
      for (int i = stride; i < n; i += 2 * stride) {
        if (checker_.inCollision(a + (b - a) * (static_cast<double>(i) / n))) return false;
      }
    }
    return true;
  }

  bool checkMotion(const ob::State* s1, const ob::State* s2) const override {
    const bool ok = valid(toJoints(s1), toJoints(s2));
    ok ? ++valid_ : ++invalid_;
    return ok;
  }

  bool checkMotion(const ob::State* s1, const ob::State* s2,
                   std::pair<ob::State*, double>& last_valid) const override {
    const JointVector a = toJoints(s1), b = toJoints(s2);
    const int n = steps(a, b);
    for (int i = 1; i <= n; ++i) {
      if (checker_.inCollision(a + (b - a) * (static_cast<double>(i) / n))) {
        last_valid.second = static_cast<double>(i - 1) / n;
        if (last_valid.first != nullptr)
          fromJoints(a + (b - a) * last_valid.second, last_valid.first);
        ++invalid_;
        return false;
      }
    }
    ++valid_;
    return true;
  }

 private:
  const CollisionChecker& checker_;
  JointVector reach_;
  double resolution_;
};

}  // namespace

PlanTarget PlanTarget::topGrasp(const Eigen::Vector3d& p_BaseTool) {
  PlanTarget t;
  t.kind = Kind::kTopGrasp;
  t.X_BaseTool.translation() = p_BaseTool;
  return t;
}

PlanTarget PlanTarget::pose(const Eigen::Isometry3d& X_BaseTool) {
  PlanTarget t;
  t.kind = Kind::kPose;
  t.X_BaseTool = X_BaseTool;
  return t;
}

const char* toString(PlanStatus status) {
  switch (status) {
    case PlanStatus::kSuccess:
      return "success";
    case PlanStatus::kStartOutOfLimits:
      return "start outside the joint limits";
    case PlanStatus::kStartInCollision:
      return "start in collision";
    case PlanStatus::kGoalOutOfReach:
      return "target out of reach";
    case PlanStatus::kGoalJointLimits:
      return "target beyond the joint limits";
    case PlanStatus::kGoalInCollision:
      return "target in collision";
    case PlanStatus::kNoPathFound:
      return "no path found";
  }
  return "unknown";
}

bool seedPlanningRandomness(std::uint32_t seed) {
  static bool seeded = false;
  static std::uint32_t used = 0;
  if (seeded) return used == seed;
  ompl::RNG::setSeed(seed);
  seeded = true;
  used = seed;
  return true;
}

struct Planner::Ompl {
  ob::StateSpacePtr space;
  ob::SpaceInformationPtr si;
  std::shared_ptr<ResolutionMotionValidator> validator;
  PlannerFactory factory;
  IkSolver ik;
  explicit Ompl(const RobotModel& model) : ik(model) {}
};

Planner::Planner(const RobotModel& model, const CollisionChecker& checker, PlannerParams params,
                 const Clock* clock)
    : model_(model),
      checker_(checker),
      params_(std::move(params)),
      clock_(clock),
      ompl_(std::make_unique<Ompl>(model)) {
  const auto& factories = plannerFactories();
  const auto it = std::find_if(factories.begin(), factories.end(),
                               [&](const auto& f) { return f.first == params_.planner; });
  if (it == factories.end()) {
    std::string known;
    for (const auto& f : factories) known += (known.empty() ? "" : ", ") + f.first;
    throw std::invalid_argument("Planner: unknown planner '" + params_.planner +
                                "' (known: " + known + ")");
  }
  if (!(params_.motion_resolution > 0.0) || !(params_.velocity_scale > 0.0) ||
      params_.velocity_scale > 1.0 || !(params_.acceleration_scale > 0.0) ||
      params_.acceleration_scale > 1.0 || params_.max_goal_configurations < 1) {
    throw std::invalid_argument(
        format("Planner: need motion_resolution > 0 (got %g m), velocity_scale and "
               "acceleration_scale in (0, 1] (got %g, %g), max_goal_configurations >= 1 (got %g)",
               params_.motion_resolution, params_.velocity_scale, params_.acceleration_scale,
               params_.max_goal_configurations));
  }
  // OMPL logs every query at INFO on stderr; its log level is process-wide.
  ompl::msg::setLogLevel(ompl::msg::LOG_ERROR);
  ompl_->factory = it->second;
  auto space = std::make_shared<ob::RealVectorStateSpace>(kArmDof);
  ob::RealVectorBounds bounds(kArmDof);
  for (int i = 0; i < kArmDof; ++i) {
    bounds.setLow(i, model.lowerLimits()[i]);
    bounds.setHigh(i, model.upperLimits()[i]);
  }
  space->setBounds(bounds);
  ompl_->space = space;
  ompl_->si = std::make_shared<ob::SpaceInformation>(space);
  const CollisionChecker* c = &checker_;
  ompl_->si->setStateValidityChecker([c, si = ompl_->si.get()](const ob::State* s) {
    return si->satisfiesBounds(s) && !c->inCollision(toJoints(s));
  });
  if (params_.ompl_default_segment_fraction > 0.0) {
    ompl_->si->setStateValidityCheckingResolution(params_.ompl_default_segment_fraction);
  } else {
    ompl_->validator = std::make_shared<ResolutionMotionValidator>(
        ompl_->si.get(), checker_, model.jointReach(), params_.motion_resolution);
    ompl_->si->setMotionValidator(ompl_->validator);
  }
  ompl_->si->setup();
}

Planner::~Planner() = default;

std::vector<std::string> Planner::plannerNames() {
  std::vector<std::string> names;
  for (const auto& f : plannerFactories()) names.push_back(f.first);
  return names;
}

bool Planner::motionValid(const JointVector& a, const JointVector& b) const {
  if (ompl_->validator) return !checker_.inCollision(a) && ompl_->validator->valid(a, b);
  ob::State* sa = ompl_->si->allocState();
  ob::State* sb = ompl_->si->allocState();
  fromJoints(a, sa);
  fromJoints(b, sb);
  const bool ok = ompl_->si->isValid(sa) && ompl_->si->checkMotion(sa, sb);
  ompl_->si->freeState(sa);
  ompl_->si->freeState(sb);
  return ok;
}

PlanResult Planner::finish(PlanResult result) const {
  result.status = PlanStatus::kSuccess;
  result.reason.clear();
  result.trajectory =
      Trajectory::fromPath(result.path, model_.maxVelocities() * params_.velocity_scale,
                           model_.maxAccelerations() * params_.acceleration_scale);
  return result;
}

PlanResult Planner::search(const JointVector& start, const std::vector<JointVector>& goals,
                           const std::function<bool()>& cancel) const {
  PlanResult result;
  const std::uint64_t checks0 = checker_.checkCount();
  if (params_.try_direct_path) {
    for (const auto& g : goals) {
      if (motionValid(start, g)) {
        result.path = {start, g};
        result.direct = true;
        result.collision_checks = checker_.checkCount() - checks0;
        return finish(std::move(result));
      }
    }
  }
  const ob::SpaceInformationPtr& si = ompl_->si;
  auto pdef = std::make_shared<ob::ProblemDefinition>(si);
  ob::ScopedState<> s(ompl_->space);
  fromJoints(start, s.get());
  pdef->addStartState(s);
  auto goal = std::make_shared<ob::GoalStates>(si);
  for (const auto& g : goals) {
    ob::ScopedState<> gs(ompl_->space);
    fromJoints(g, gs.get());
    goal->addState(gs);
  }
  pdef->setGoal(goal);
  ob::PlannerPtr planner = ompl_->factory(si);
  if (params_.range > 0.0 && planner->params().hasParam("range")) {
    planner->params().setParam("range", std::to_string(params_.range));
  }
  planner->setProblemDefinition(pdef);
  planner->setup();
  const Timestamp deadline =
      clock_ ? clock_->now() + fromSeconds(params_.timeout) : Timestamp::max();
  bool cancelled = false;
  const ob::PlannerTerminationCondition ptc([&] {
    if (cancel && cancel()) cancelled = true;
    return cancelled || checker_.checkCount() - checks0 > params_.max_collision_checks ||
           (clock_ && clock_->now() > deadline);
  });
  const ob::PlannerStatus status = planner->solve(ptc);
  if (status != ob::PlannerStatus::EXACT_SOLUTION) {
    result.status = PlanStatus::kNoPathFound;
    result.reason = cancelled
                        ? std::string("cancelled")
                        : "no collision-free path found by " + params_.planner +
                              format(" within %.3f s or %.0f collision checks", params_.timeout,
                                     static_cast<double>(params_.max_collision_checks));
    result.collision_checks = checker_.checkCount() - checks0;
    return result;
  }
  auto& path = *pdef->getSolutionPath()->as<og::PathGeometric>();
  if (params_.simplify) {
    og::PathSimplifier simplifier(si);
    if (params_.ompl_default_segment_fraction > 0.0) {
      simplifier.simplifyMax(path);
    } else {
      simplifier.reduceVertices(path);
      simplifier.shortcutPath(path, static_cast<unsigned>(params_.shortcut_attempts));
      simplifier.reduceVertices(path);
    }
  }
  for (std::size_t i = 0; i < path.getStateCount(); ++i)
    result.path.push_back(toJoints(path.getState(i)));
  result.collision_checks = checker_.checkCount() - checks0;
  return finish(std::move(result));
}

bool Planner::startRefused(const JointVector& start, PlanResult& refused) const {
  for (int i = 0; i < kArmDof; ++i) {
    if (start[i] < model_.lowerLimits()[i] - 1e-9 || start[i] > model_.upperLimits()[i] + 1e-9) {
      refused.status = PlanStatus::kStartOutOfLimits;
      refused.reason = "start: " + model_.armJoints()[i].name +
                       format(" = %.3f rad is outside [%.3f, %.3f]", start[i],
                              model_.lowerLimits()[i], model_.upperLimits()[i]);
      return true;
    }
  }
  if (checker_.inCollision(start)) {
    refused.status = PlanStatus::kStartInCollision;
    const std::string what = checker_.describeCollision(start);
    refused.reason =
        "start configuration is in collision" + (what.empty() ? "" : " (" + what + ")");
    return true;
  }
  return false;
}

PlanResult Planner::planToJoints(const JointVector& start, const JointVector& goal,
                                 const std::function<bool()>& cancel) const {
  PlanResult refused;
  if (startRefused(start, refused)) return refused;
  if (!model_.withinLimits(goal)) {
    refused.status = PlanStatus::kGoalJointLimits;
    refused.reason = "goal configuration is outside the joint limits";
    return refused;
  }
  if (checker_.inCollision(goal)) {
    refused.status = PlanStatus::kGoalInCollision;
    const std::string what = checker_.describeCollision(goal);
    refused.reason = "goal configuration is in collision" + (what.empty() ? "" : " (" + what + ")");
    return refused;
  }
  return search(start, {goal}, cancel);
}

PlanResult Planner::plan(const JointVector& start, const PlanTarget& target,
                         const std::function<bool()>& cancel) const {
  const Eigen::Vector3d p = target.X_BaseTool.translation();
  const std::string where = format("target (%.3f, %.3f, %.3f) m", p.x(), p.y(), p.z());
  PlanResult refused;
  if (checker_.pointInObstacle(p)) {
    refused.status = PlanStatus::kGoalInCollision;
    refused.reason = where + " lies inside an obstacle";
    return refused;
  }
  std::vector<JointVector> solutions;
  const auto free = [this](const JointVector& q) { return !checker_.inCollision(q); };
  const IkStatus ik = target.kind == PlanTarget::Kind::kTopGrasp
                          ? ompl_->ik.solveTopGrasp(p, start, solutions, free)
                          : ompl_->ik.solve(target.X_BaseTool, start, solutions, free);
  switch (ik) {
    case IkStatus::kSuccess:
      break;
    case IkStatus::kOutOfReach:
      refused.status = PlanStatus::kGoalOutOfReach;
      refused.reason = where + " is out of reach";
      return refused;
    case IkStatus::kJointLimits:
      refused.status = PlanStatus::kGoalJointLimits;
      refused.reason = where + " is reachable only beyond the joint limits";
      return refused;
    case IkStatus::kCollision: {
      refused.status = PlanStatus::kGoalInCollision;
      refused.reason = where + ": every arm configuration reaching it collides";
      std::vector<JointVector> any;
      if (target.kind == PlanTarget::Kind::kTopGrasp) {
        ompl_->ik.solveTopGrasp(p, start, any);
      } else {
        ompl_->ik.solve(target.X_BaseTool, start, any);
      }
      if (!any.empty()) {
        const std::string what = checker_.describeCollision(any.front());
        if (!what.empty()) refused.reason += " (" + what + ")";
      }
      return refused;
    }
  }
  // Start checks come after IK so that a bad target is reported even from a bad start.
  if (startRefused(start, refused)) return refused;
  solutions.resize(std::min<std::size_t>(solutions.size(), params_.max_goal_configurations));
  return search(start, solutions, cancel);
}

}  // namespace laserbt::motion
