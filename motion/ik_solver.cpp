#include "motion/ik_solver.h"

#include <algorithm>
#include <cmath>

namespace laserbt::motion {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kTwoPi = 2.0 * kPi;

/// Brings angle q to q + 2 pi k nearest `seed` among the values inside [lower, upper]; if none
/// is inside, the value nearest the seed.
double unwrapNear(double q, double seed, double lower, double upper) {
  q = std::remainder(q - seed, kTwoPi) + seed;  // nearest the seed
  if (q >= lower && q <= upper) return q;
  for (double alt : {q - kTwoPi, q + kTwoPi}) {
    if (alt >= lower && alt <= upper) return alt;
  }
  return q;
}

Eigen::Vector3d rotationError(const Eigen::Matrix3d& R_target, const Eigen::Matrix3d& R) {
  const Eigen::AngleAxisd aa(R_target * R.transpose());
  return aa.angle() * aa.axis();
}

/// Damped least squares step J^T (J J^T + lambda^2 I)^-1 e.
JointVector dlsStep(const Jacobian& J, const Eigen::Matrix<double, 6, 1>& e, double lambda) {
  const Eigen::Matrix<double, 6, 6> A =
      J * J.transpose() + lambda * lambda * Eigen::Matrix<double, 6, 6>::Identity();
  return J.transpose() * A.ldlt().solve(e);
}

}  // namespace

const char* toString(IkStatus status) {
  switch (status) {
    case IkStatus::kSuccess:
      return "success";
    case IkStatus::kOutOfReach:
      return "out of reach";
    case IkStatus::kJointLimits:
      return "outside the joint limits";
    case IkStatus::kCollision:
      return "in collision";
  }
  return "unknown";
}

Eigen::Matrix3d topGraspRotation(double yaw) {
  Eigen::Matrix3d R;
  const double c = std::cos(yaw), s = std::sin(yaw);
  R.col(0) = Eigen::Vector3d(c, s, 0.0);
  R.col(1) = Eigen::Vector3d(s, -c, 0.0);
  R.col(2) = Eigen::Vector3d(0.0, 0.0, -1.0);
  return R;
}

IkSolver::IkSolver(const RobotModel& model, IkOptions options) : model_(model), options_(options) {}

void IkSolver::analyticBranches(const Eigen::Isometry3d& X_BaseTool, const JointVector& seed,
                                std::vector<JointVector>& out) const {
  const SphericalWristGeometry& g = *model_.sphericalWrist();
  const Eigen::Matrix3d& R = X_BaseTool.linear();
  const Eigen::Vector3d c = X_BaseTool.translation() - g.wrist_to_tool * R.col(2);
  // The wrist centre in the frame turned by q1 is (u, lateral_offset, shoulder_height + h).
  const double d = g.lateral_offset;
  const double r2 = c.x() * c.x() + c.y() * c.y() - d * d;
  if (r2 < -1e-12) return;  // inside the cylinder the lateral offset sweeps around the base axis
  const double r = std::sqrt(std::max(r2, 0.0));
  const double h = c.z() - g.shoulder_height;
  const double a = g.upper_arm, b = g.forearm;
  const double cos3 = (r * r + h * h - a * a - b * b) / (2.0 * a * b);
  if (std::abs(cos3) > 1.0 + 1e-12) return;
  const double q3_abs = std::acos(std::clamp(cos3, -1.0, 1.0));
  const JointVector& lo = model_.lowerLimits();
  const JointVector& hi = model_.upperLimits();
  for (int shoulder = 0; shoulder < 2; ++shoulder) {
    const double u = shoulder ? -r : r;
    // On the base axis q1 is free: keep the seed's.
    const double q1 = (c.x() * c.x() + c.y() * c.y() < 1e-24)
                          ? seed[0] + (shoulder ? kPi : 0.0)
                          : std::atan2(c.y(), c.x()) - std::atan2(d, u);
    for (int elbow = 0; elbow < 2; ++elbow) {
      const double q3 = elbow ? -q3_abs : q3_abs;
      const double q2 = std::atan2(u, h) - std::atan2(b * std::sin(q3), a + b * std::cos(q3));
      const Eigen::Matrix3d R03 = (Eigen::AngleAxisd(q1, Eigen::Vector3d::UnitZ()) *
                                   Eigen::AngleAxisd(q2 + q3, Eigen::Vector3d::UnitY()))
                                      .toRotationMatrix();
      const Eigen::Matrix3d W = R03.transpose() * R;  // = Rz(q4) Ry(q5) Rz(q6)
      const double s5 = std::hypot(W(0, 2), W(1, 2));
      for (int flip = 0; flip < 2; ++flip) {
        double q4, q5, q6;
        if (s5 < 1e-9) {
          if (flip) break;  // one wrist solution family on the wrist singularity
          q4 = seed[3];
          if (W(2, 2) > 0) {
            q5 = 0.0;
            q6 = std::atan2(W(1, 0), W(0, 0)) - q4;
          } else {
            q5 = kPi;
            q6 = q4 - std::atan2(-W(1, 0), -W(0, 0));
          }
        } else if (!flip) {
          q5 = std::atan2(s5, W(2, 2));
          q4 = std::atan2(W(1, 2), W(0, 2));
          q6 = std::atan2(W(2, 1), -W(2, 0));
        } else {
          q5 = std::atan2(-s5, W(2, 2));
          q4 = std::atan2(-W(1, 2), -W(0, 2));
          q6 = std::atan2(-W(2, 1), W(2, 0));
        }
        JointVector q;
        q << q1, q2, q3, q4, q5, q6;
        for (int i = 0; i < kArmDof; ++i) q[i] = unwrapNear(q[i], seed[i], lo[i], hi[i]);
        out.push_back(q);
      }
    }
  }
}

bool IkSolver::refine(const Eigen::Isometry3d& X_BaseTool, JointVector& q) const {
  Eigen::Isometry3d X;
  Jacobian J;
  for (int it = 0; it <= options_.max_iterations; ++it) {
    model_.toolPoseAndJacobian(q, X, J);
    Eigen::Matrix<double, 6, 1> e;
    e.head<3>() = X_BaseTool.translation() - X.translation();
    e.tail<3>() = rotationError(X_BaseTool.linear(), X.linear());
    if (e.head<3>().norm() <= options_.position_tolerance &&
        e.tail<3>().norm() <= options_.orientation_tolerance) {
      return true;
    }
    if (it == options_.max_iterations) break;
    // Limit the step so the linearisation holds far from the solution.
    const double scale = std::min(1.0, 0.3 / std::max(e.head<3>().norm(), 1e-12));
    const double wscale = std::min(1.0, 0.5 / std::max(e.tail<3>().norm(), 1e-12));
    e.head<3>() *= scale;
    e.tail<3>() *= wscale;
    q += dlsStep(J, e, 1e-4);
  }
  return false;
}

bool IkSolver::refineTopGrasp(const Eigen::Vector3d& p_BaseTool, JointVector& q) const {
  const Eigen::Vector3d down(0.0, 0.0, -1.0);
  Eigen::Isometry3d X;
  Jacobian J;
  for (int it = 0; it <= options_.max_iterations; ++it) {
    model_.toolPoseAndJacobian(q, X, J);
    const Eigen::Vector3d z = X.linear().col(2);
    Eigen::Matrix<double, 6, 1> e;
    e.head<3>() = p_BaseTool - X.translation();
    const Eigen::Vector3d axis = z.cross(down);
    const double angle = std::atan2(axis.norm(), z.dot(down));
    if (axis.norm() > 1e-15) {
      e.tail<3>() = axis.normalized() * angle;
    } else if (angle > 1.0) {
      e.tail<3>() = Eigen::Vector3d::UnitX() * kPi;  // pointing straight up: any axis will do
    } else {
      e.tail<3>().setZero();
    }
    if (e.head<3>().norm() <= options_.position_tolerance &&
        e.tail<3>().norm() <= options_.orientation_tolerance) {
      return true;
    }
    if (it == options_.max_iterations) break;
    // Yaw about the tool axis is free: remove it from the angular rows.
    const Eigen::Matrix3d P = Eigen::Matrix3d::Identity() - z * z.transpose();
    J.bottomRows<3>() = P * J.bottomRows<3>();
    e.tail<3>() = P * e.tail<3>();
    const double scale = std::min(1.0, 0.3 / std::max(e.head<3>().norm(), 1e-12));
    e.head<3>() *= scale;
    q += dlsStep(J, e, 1e-3);
  }
  return false;
}

IkStatus IkSolver::finish(std::vector<JointVector>& raw, const JointVector& seed,
                          std::vector<JointVector>& solutions,
                          const ConfigurationFilter& filter) const {
  solutions.clear();
  if (raw.empty()) return IkStatus::kOutOfReach;
  std::sort(raw.begin(), raw.end(), [&](const JointVector& a, const JointVector& b) {
    return (a - seed).squaredNorm() < (b - seed).squaredNorm();
  });
  bool any_within_limits = false;
  for (const auto& q : raw) {
    if (!model_.withinLimits(q, 1e-9)) continue;
    any_within_limits = true;
    bool duplicate = false;
    for (const auto& s : solutions) duplicate = duplicate || (s - q).norm() < 1e-6;
    if (duplicate) continue;
    if (filter && !filter(q)) continue;
    solutions.push_back(q.cwiseMax(model_.lowerLimits()).cwiseMin(model_.upperLimits()));
  }
  if (!solutions.empty()) return IkStatus::kSuccess;
  return any_within_limits ? IkStatus::kCollision : IkStatus::kJointLimits;
}

IkStatus IkSolver::solve(const Eigen::Isometry3d& X_BaseTool, const JointVector& seed,
                         std::vector<JointVector>& solutions, const ConfigurationFilter& filter,
                         std::mt19937_64* rng) const {
  std::vector<JointVector> raw;
  if (model_.sphericalWrist() != nullptr) {
    std::vector<JointVector> branches;
    analyticBranches(X_BaseTool, seed, branches);
    for (auto& q : branches) {
      if (refine(X_BaseTool, q)) raw.push_back(q);
    }
  } else {
    JointVector q = seed;
    if (refine(X_BaseTool, q)) raw.push_back(q);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    for (int k = 0; rng != nullptr && k < options_.random_seeds; ++k) {
      for (int i = 0; i < kArmDof; ++i) {
        q[i] = model_.lowerLimits()[i] +
               unit(*rng) * (model_.upperLimits()[i] - model_.lowerLimits()[i]);
      }
      if (refine(X_BaseTool, q)) raw.push_back(q);
    }
  }
  const JointVector& lo = model_.lowerLimits();
  const JointVector& hi = model_.upperLimits();
  for (auto& q : raw) {
    for (int i = 0; i < kArmDof; ++i) q[i] = unwrapNear(q[i], seed[i], lo[i], hi[i]);
  }
  return finish(raw, seed, solutions, filter);
}

IkStatus IkSolver::solveTopGrasp(const Eigen::Vector3d& p_BaseTool, const JointVector& seed,
                                 std::vector<JointVector>& solutions,
                                 const ConfigurationFilter& filter, std::mt19937_64* rng) const {
  const JointVector& lo = model_.lowerLimits();
  const JointVector& hi = model_.upperLimits();
  std::vector<JointVector> raw;
  if (model_.sphericalWrist() != nullptr) {
    // With a spherical wrist and the tool on joint 6's axis, the free yaw is exactly q6: solve
    // for one yaw, then choose q6 near the seed (and a few alternatives for collisions).
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.linear() = topGraspRotation(0.0);
    X.translation() = p_BaseTool;
    std::vector<JointVector> branches;
    analyticBranches(X, seed, branches);
    const double q6_near = std::clamp(seed[5], lo[5], hi[5]);
    for (auto& q : branches) {
      if (!refine(X, q)) continue;
      for (int k : {0, 1, -1, 2, -2}) {
        JointVector v = q;
        v[5] = std::clamp(q6_near + k * options_.top_grasp_yaw_step, lo[5], hi[5]);
        raw.push_back(v);
      }
    }
  } else {
    JointVector q = seed;
    if (refineTopGrasp(p_BaseTool, q)) raw.push_back(q);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    for (int k = 0; rng != nullptr && k < options_.random_seeds; ++k) {
      for (int i = 0; i < kArmDof; ++i) q[i] = lo[i] + unit(*rng) * (hi[i] - lo[i]);
      if (refineTopGrasp(p_BaseTool, q)) raw.push_back(q);
    }
    for (auto& v : raw) {
      for (int i = 0; i < kArmDof; ++i) v[i] = unwrapNear(v[i], seed[i], lo[i], hi[i]);
    }
  }
  return finish(raw, seed, solutions, filter);
}

}  // namespace laserbt::motion
