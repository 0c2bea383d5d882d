#include "motion/robot_model.h"

#include <tinyxml2.h>
#include <urdf_parser/urdf_parser.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>
#include <map>
#include <numeric>
#include <sstream>
#include <stdexcept>

#ifndef LASERBT_MOTION_MODELS_DIR
#error "LASERBT_MOTION_MODELS_DIR must be defined by the build"
#endif

namespace laserbt::motion {
namespace {

std::string readFile(const std::string& path, const char* what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(std::string("cannot read ") + what + " file '" + path + "'");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

Eigen::Isometry3d toIsometry(const urdf::Pose& pose) {
  double x, y, z, w;
  pose.rotation.getQuaternion(x, y, z, w);
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::Quaterniond(w, x, y, z).normalized().toRotationMatrix();
  X.translation() = Eigen::Vector3d(pose.position.x, pose.position.y, pose.position.z);
  return X;
}

/// Joint name -> value of the `acceleration` attribute on its <limit>, read with tinyxml2 since
/// urdfdom drops unknown attributes.
std::map<std::string, double> readAccelerations(const std::string& xml, const std::string& source) {
  std::map<std::string, double> out;
  tinyxml2::XMLDocument doc;
  if (doc.Parse(xml.c_str(), xml.size()) != tinyxml2::XML_SUCCESS) {
    throw std::runtime_error(source + ": XML error: " + doc.ErrorStr());
  }
  const auto* robot = doc.FirstChildElement("robot");
  if (robot == nullptr) throw std::runtime_error(source + ": no <robot> element");
  for (const auto* j = robot->FirstChildElement("joint"); j; j = j->NextSiblingElement("joint")) {
    const auto* limit = j->FirstChildElement("limit");
    const char* name = j->Attribute("name");
    if (limit == nullptr || name == nullptr) continue;
    double a = 0.0;
    if (limit->QueryDoubleAttribute("acceleration", &a) == tinyxml2::XML_SUCCESS) {
      if (!(a > 0.0)) {
        throw std::runtime_error(source + ":" + std::to_string(limit->GetLineNum()) + ": joint '" +
                                 name + "': acceleration must be > 0, got " + std::to_string(a));
      }
      out[name] = a;
    }
  }
  return out;
}

std::vector<std::pair<std::string, std::string>> readDisabledCollisions(const std::string& xml,
                                                                        const std::string& source) {
  std::vector<std::pair<std::string, std::string>> out;
  if (xml.empty()) return out;
  tinyxml2::XMLDocument doc;
  if (doc.Parse(xml.c_str(), xml.size()) != tinyxml2::XML_SUCCESS) {
    throw std::runtime_error(source + ": XML error: " + doc.ErrorStr());
  }
  const auto* robot = doc.FirstChildElement("robot");
  if (robot == nullptr) throw std::runtime_error(source + ": no <robot> element");
  for (const auto* d = robot->FirstChildElement("disable_collisions"); d;
       d = d->NextSiblingElement("disable_collisions")) {
    const char* a = d->Attribute("link1");
    const char* b = d->Attribute("link2");
    if (a == nullptr || b == nullptr) {
      throw std::runtime_error(source + ":" + std::to_string(d->GetLineNum()) +
                               ": <disable_collisions> needs link1 and link2");
    }
    out.emplace_back(a, b);
  }
  return out;
}

bool near(double a, double b, double tol = 1e-9) { return std::abs(a - b) <= tol; }

}  // namespace

/// Builds a RobotModel from a parsed urdfdom model; a friend so the model stays immutable.
class RobotModelBuilder {
 public:
  static RobotModel build(const urdf::ModelInterface& urdf, const std::string& urdf_xml,
                          const std::string& srdf_xml, const RobotModelOptions& options,
                          const std::string& source);
};

RobotModel RobotModelBuilder::build(const urdf::ModelInterface& urdf, const std::string& urdf_xml,
                                    const std::string& srdf_xml, const RobotModelOptions& options,
                                    const std::string& source) {
  RobotModel m;
  m.name_ = urdf.getName();
  const auto accelerations = readAccelerations(urdf_xml, source);

  // Links and joints in breadth-first (topological) order from the root.
  std::map<std::string, int> link_index;
  std::vector<urdf::JointConstSharedPtr> urdf_joints;
  {
    std::vector<urdf::LinkConstSharedPtr> queue{urdf.getRoot()};
    for (std::size_t i = 0; i < queue.size(); ++i) {
      link_index[queue[i]->name] = static_cast<int>(i);
      m.link_names_.push_back(queue[i]->name);
      for (const auto& j : queue[i]->child_joints) {
        urdf_joints.push_back(j);
        queue.push_back(urdf.getLink(j->child_link_name));
      }
    }
  }
  const int link_count = static_cast<int>(m.link_names_.size());
  m.link_parent_joint_.assign(link_count, -1);
  const auto tool_it = link_index.find(options.tool_link);
  if (tool_it == link_index.end()) {
    throw std::runtime_error(source + ": no tool link named '" + options.tool_link + "'");
  }
  m.tool_link_ = tool_it->second;

  for (const auto& uj : urdf_joints) {
    RobotModel::Joint j;
    j.parent_link = link_index.at(uj->parent_link_name);
    j.child_link = link_index.at(uj->child_link_name);
    j.X_ParentJoint = toIsometry(uj->parent_to_joint_origin_transform);
    j.axis = Eigen::Vector3d(uj->axis.x, uj->axis.y, uj->axis.z);
    switch (uj->type) {
      case urdf::Joint::FIXED:
        j.type = RobotModel::Joint::Type::kFixed;
        break;
      case urdf::Joint::REVOLUTE:
        j.type = RobotModel::Joint::Type::kRevolute;
        break;
      case urdf::Joint::PRISMATIC:
        j.type = RobotModel::Joint::Type::kPrismatic;
        break;
      default:
        throw std::runtime_error(source + ": joint '" + uj->name +
                                 "': only fixed, revolute and prismatic joints are supported");
    }
    if (j.type != RobotModel::Joint::Type::kFixed) {
      if (!(j.axis.norm() > 0.0)) {
        throw std::runtime_error(source + ": joint '" + uj->name + "' has a zero axis");
      }
      j.axis.normalize();
    }
    m.link_parent_joint_[j.child_link] = static_cast<int>(m.joints_.size());
    m.joints_.push_back(j);
  }

  // The arm chain: the path root -> tool.
  for (int link = m.tool_link_; m.link_parent_joint_[link] >= 0;) {
    const int ji = m.link_parent_joint_[link];
    m.chain_.push_back(ji);
    link = m.joints_[ji].parent_link;
  }
  std::reverse(m.chain_.begin(), m.chain_.end());
  int arm_count = 0;
  for (int ji : m.chain_) {
    auto& j = m.joints_[ji];
    const auto& uj = urdf_joints[ji];
    if (j.type == RobotModel::Joint::Type::kFixed) continue;
    if (j.type != RobotModel::Joint::Type::kRevolute || uj->mimic) {
      throw std::runtime_error(source + ": joint '" + uj->name +
                               "' on the arm chain must be a plain revolute joint");
    }
    if (arm_count == kArmDof) {
      throw std::runtime_error(source + ": more than " + std::to_string(kArmDof) +
                               " movable joints between the root and '" + options.tool_link + "'");
    }
    if (!uj->limits || !(uj->limits->upper > uj->limits->lower) || !(uj->limits->velocity > 0.0)) {
      throw std::runtime_error(source + ": joint '" + uj->name +
                               "' needs <limit lower < upper, velocity > 0>");
    }
    j.variable = arm_count;
    m.arm_joint_index_[arm_count] = ji;
    JointLimits& lim = m.arm_joints_[arm_count];
    lim.name = uj->name;
    lim.lower = uj->limits->lower;
    lim.upper = uj->limits->upper;
    lim.max_velocity = uj->limits->velocity;
    const auto acc = accelerations.find(uj->name);
    lim.max_acceleration = acc != accelerations.end() ? acc->second : options.default_acceleration;
    m.lower_[arm_count] = lim.lower;
    m.upper_[arm_count] = lim.upper;
    m.max_velocity_[arm_count] = lim.max_velocity;
    m.max_acceleration_[arm_count] = lim.max_acceleration;
    ++arm_count;
  }
  if (arm_count != kArmDof) {
    throw std::runtime_error(source + ": expected " + std::to_string(kArmDof) +
                             " revolute joints between the root and '" + options.tool_link +
                             "', found " + std::to_string(arm_count));
  }

  // Joints off the chain: the gripper's driving joint and mimics.
  std::map<std::string, int> variable_of;
  for (int i = 0; i < kArmDof; ++i) variable_of[m.arm_joints_[i].name] = i;
  for (std::size_t ji = 0; ji < m.joints_.size(); ++ji) {
    const auto& uj = urdf_joints[ji];
    auto& j = m.joints_[ji];
    if (j.type == RobotModel::Joint::Type::kFixed || j.variable >= 0 || uj->mimic) continue;
    if (uj->name != options.gripper_joint) {
      throw std::runtime_error(source + ": movable joint '" + uj->name +
                               "' is neither on the arm chain, the gripper joint '" +
                               options.gripper_joint + "', nor a mimic joint");
    }
    if (!uj->limits) {
      throw std::runtime_error(source + ": gripper joint '" + uj->name + "' needs <limit>");
    }
    j.variable = kArmDof;
    m.gripper_variable_ = kArmDof;
    variable_of[uj->name] = kArmDof;
    m.gripper_limits_.name = uj->name;
    m.gripper_limits_.lower = uj->limits->lower;
    m.gripper_limits_.upper = uj->limits->upper;
    m.gripper_limits_.max_velocity = uj->limits->velocity;
    const auto acc = accelerations.find(uj->name);
    m.gripper_limits_.max_acceleration =
        acc != accelerations.end() ? acc->second : options.default_acceleration;
  }
  for (std::size_t ji = 0; ji < m.joints_.size(); ++ji) {
    const auto& uj = urdf_joints[ji];
    if (!uj->mimic) continue;
    const auto v = variable_of.find(uj->mimic->joint_name);
    if (v == variable_of.end()) {
      throw std::runtime_error(source + ": joint '" + uj->name + "' mimics unknown joint '" +
                               uj->mimic->joint_name + "'");
    }
    m.joints_[ji].variable = v->second;
    m.joints_[ji].multiplier = uj->mimic->multiplier;
    m.joints_[ji].offset = uj->mimic->offset;
  }

  // Per link: last arm joint on its path from the root (for point Jacobians).
  m.link_last_arm_joint_.assign(link_count, -1);
  for (std::size_t ji = 0; ji < m.joints_.size(); ++ji) {
    const auto& j = m.joints_[ji];
    const bool arm = j.variable >= 0 && j.variable < kArmDof &&
                     m.arm_joint_index_[j.variable] == static_cast<int>(ji);
    m.link_last_arm_joint_[j.child_link] = arm ? j.variable : m.link_last_arm_joint_[j.parent_link];
  }

  // Collision geometry: cylinders with matching sphere caps become capsules.
  for (int li = 0; li < link_count; ++li) {
    const auto link = urdf.getLink(m.link_names_[li]);
    struct Sphere {
      Eigen::Vector3d c;
      double r;
      bool used;
    };
    std::vector<Sphere> spheres;
    std::vector<LinkCapsule> cylinders;
    for (const auto& col : link->collision_array) {
      if (!col || !col->geometry) continue;
      const Eigen::Isometry3d X = toIsometry(col->origin);
      switch (col->geometry->type) {
        case urdf::Geometry::SPHERE: {
          const auto& s = static_cast<const urdf::Sphere&>(*col->geometry);
          spheres.push_back({X.translation(), s.radius, false});
          break;
        }
        case urdf::Geometry::CYLINDER: {
          const auto& c = static_cast<const urdf::Cylinder&>(*col->geometry);
          const Eigen::Vector3d half = X.linear() * Eigen::Vector3d(0, 0, 0.5 * c.length);
          cylinders.push_back({li, X.translation() - half, X.translation() + half, c.radius});
          break;
        }
        case urdf::Geometry::BOX:
          throw std::runtime_error(source + ": link '" + m.link_names_[li] +
                                   "': box collision shapes are not supported on the robot "
                                   "(use capsules: cylinder + sphere caps, or spheres)");
        default:
          throw std::runtime_error(source + ": link '" + m.link_names_[li] +
                                   "': mesh collision shapes are not supported on the robot "
                                   "(use capsules: cylinder + sphere caps, or spheres)");
      }
    }
    for (auto& cyl : cylinders) {
      // A cylinder is enclosed by its capsule; caps that coincide with it are absorbed.
      for (auto& s : spheres) {
        if (!s.used && near(s.r, cyl.radius, 1e-9) &&
            ((s.c - cyl.a).norm() < 1e-9 || (s.c - cyl.b).norm() < 1e-9)) {
          s.used = true;
        }
      }
      m.capsules_.push_back(cyl);
    }
    for (const auto& s : spheres) {
      if (!s.used) m.capsules_.push_back({li, s.c, s.c, s.r});
    }
  }

  // Allowed collisions: rigid groups, and groups joined by one movable joint.
  std::vector<int> group(link_count);
  std::iota(group.begin(), group.end(), 0);
  std::function<int(int)> find = [&](int x) {
    return group[x] == x ? x : group[x] = find(group[x]);
  };
  for (const auto& j : m.joints_) {
    if (j.type == RobotModel::Joint::Type::kFixed) group[find(j.child_link)] = find(j.parent_link);
  }
  m.allowed_matrix_.assign(static_cast<std::size_t>(link_count) * link_count, 0);
  auto allow = [&](int a, int b) {
    if (a == b) return;
    m.allowed_matrix_[a * link_count + b] = m.allowed_matrix_[b * link_count + a] = 1;
  };
  for (int a = 0; a < link_count; ++a) {
    for (int b = 0; b < link_count; ++b) {
      if (find(a) == find(b)) allow(a, b);
    }
  }
  for (const auto& j : m.joints_) {
    if (j.type == RobotModel::Joint::Type::kFixed) continue;
    for (int a = 0; a < link_count; ++a) {
      for (int b = 0; b < link_count; ++b) {
        if (find(a) == find(j.parent_link) && find(b) == find(j.child_link)) allow(a, b);
      }
    }
  }
  for (const auto& [a, b] : readDisabledCollisions(srdf_xml, source + " (SRDF)")) {
    const auto ia = link_index.find(a);
    const auto ib = link_index.find(b);
    if (ia == link_index.end() || ib == link_index.end()) {
      throw std::runtime_error(source + " (SRDF): <disable_collisions> names unknown link '" +
                               (ia == link_index.end() ? a : b) + "'");
    }
    allow(ia->second, ib->second);
  }
  for (int a = 0; a < link_count; ++a) {
    for (int b = a + 1; b < link_count; ++b) {
      if (m.allowed_matrix_[a * link_count + b]) m.allowed_.emplace_back(a, b);
    }
  }

  // Joint reach bounds: distance from a joint's origin to anything it moves, bounded by the sum
  // of the offsets along the kinematic path (triangle inequality), plus prismatic travel.
  m.joint_reach_.setZero();
  for (int i = 0; i < kArmDof; ++i) {
    const int joint = m.arm_joint_index_[i];
    double best = 0.0;
    for (const auto& cap : m.capsules_) {
      double path = std::max(cap.a.norm(), cap.b.norm()) + cap.radius;
      bool downstream = false;
      for (int link = cap.link; m.link_parent_joint_[link] >= 0;) {
        const int ji = m.link_parent_joint_[link];
        if (ji == joint) {
          downstream = true;
          break;
        }
        const auto& j = m.joints_[ji];
        path += j.X_ParentJoint.translation().norm();
        if (j.type == RobotModel::Joint::Type::kPrismatic) {
          const JointLimits& lim = m.gripper_limits_;  // only the gripper may be prismatic
          path += std::abs(j.multiplier) * std::max(std::abs(lim.lower), std::abs(lim.upper)) +
                  std::abs(j.offset);
        }
        link = j.parent_link;
      }
      if (downstream) best = std::max(best, path);
    }
    m.joint_reach_[i] = best;
  }

  // Closed-form structure?
  {
    const Eigen::Vector3d axes[kArmDof] = {Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitY(),
                                           Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ(),
                                           Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ()};
    bool ok = true;
    double z_offset[kArmDof + 1] = {0, 0, 0, 0, 0, 0, 0};  // offset accumulated before joint i
    double y_offset = 0.0;
    int next = 0;
    for (int ji : m.chain_) {
      const auto& j = m.joints_[ji];
      const Eigen::Vector3d t = j.X_ParentJoint.translation();
      // y offsets (along the shoulder and elbow axes) are allowed before joints 2..5 only
      const bool y_ok = near(t.y(), 0) || (next >= 1 && next <= 4);
      ok = ok && j.X_ParentJoint.linear().isIdentity(1e-9) && near(t.x(), 0) && y_ok;
      z_offset[next] += t.z();
      y_offset += t.y();
      if (j.variable >= 0) {
        ok = ok && (j.axis - axes[next]).norm() < 1e-9;
        ++next;
      }
    }
    ok = ok && next == kArmDof;
    if (ok) {
      m.has_spherical_wrist_ = true;
      m.wrist_.shoulder_height = z_offset[0] + z_offset[1];
      m.wrist_.upper_arm = z_offset[2];
      m.wrist_.forearm = z_offset[3] + z_offset[4];
      m.wrist_.wrist_to_tool = z_offset[5] + z_offset[6];
      m.wrist_.lateral_offset = y_offset;
    }
  }
  return m;
}

RobotModel RobotModel::fromUrdfString(const std::string& urdf_xml, const std::string& srdf_xml,
                                      const RobotModelOptions& options,
                                      const std::string& source_name) {
  const auto urdf = urdf::parseURDF(urdf_xml);
  if (!urdf) throw std::runtime_error(source_name + ": urdfdom could not parse the URDF");
  return RobotModelBuilder::build(*urdf, urdf_xml, srdf_xml, options, source_name);
}

RobotModel RobotModel::fromUrdfFile(const std::string& urdf_path, const std::string& srdf_path,
                                    const RobotModelOptions& options) {
  const std::string urdf = readFile(urdf_path, "URDF");
  const std::string srdf = srdf_path.empty() ? std::string() : readFile(srdf_path, "SRDF");
  return fromUrdfString(urdf, srdf, options, urdf_path);
}

std::string RobotModel::modelsDirectory() { return LASERBT_MOTION_MODELS_DIR; }

RobotModel RobotModel::reference() {
  static const RobotModel model = fromUrdfFile(modelsDirectory() + "/assistive_arm.urdf",
                                               modelsDirectory() + "/assistive_arm.srdf");
  return model;
}

int RobotModel::linkIndex(const std::string& name) const {
  const auto it = std::find(link_names_.begin(), link_names_.end(), name);
  return it == link_names_.end() ? -1 : static_cast<int>(it - link_names_.begin());
}

bool RobotModel::withinLimits(const JointVector& q, double tolerance) const {
  return ((q.array() >= lower_.array() - tolerance) && (q.array() <= upper_.array() + tolerance))
      .all();
}

bool RobotModel::collisionAllowed(int link_a, int link_b) const {
  const int n = static_cast<int>(link_names_.size());
  return allowed_matrix_[link_a * n + link_b] != 0;
}

namespace {
inline Eigen::Isometry3d jointMotion(const RobotModel::Joint& j, double value) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  if (j.type == RobotModel::Joint::Type::kRevolute) {
    X.linear() = Eigen::AngleAxisd(value, j.axis).toRotationMatrix();
  } else if (j.type == RobotModel::Joint::Type::kPrismatic) {
    X.translation() = j.axis * value;
  }
  return X;
}
}  // namespace

void RobotModel::linkPoses(const JointVector& q, double gripper,
                           std::vector<Eigen::Isometry3d>& poses) const {
  poses.resize(link_names_.size());
  poses[0].setIdentity();
  for (const auto& j : joints_) {
    Eigen::Isometry3d X = poses[j.parent_link] * j.X_ParentJoint;
    if (j.variable >= 0) {
      const double v = (j.variable < kArmDof ? q[j.variable] : gripper) * j.multiplier + j.offset;
      X = X * jointMotion(j, v);
    }
    poses[j.child_link] = X;
  }
}

Eigen::Isometry3d RobotModel::toolPose(const JointVector& q) const {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  for (int ji : chain_) {
    const auto& j = joints_[ji];
    X = X * j.X_ParentJoint;
    if (j.variable >= 0) X = X * jointMotion(j, q[j.variable]);
  }
  return X;
}

void RobotModel::toolPoseAndJacobian(const JointVector& q, Eigen::Isometry3d& X_BaseTool,
                                     Jacobian& J) const {
  Eigen::Vector3d axis[kArmDof];
  Eigen::Vector3d origin[kArmDof];
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  for (int ji : chain_) {
    const auto& j = joints_[ji];
    X = X * j.X_ParentJoint;
    if (j.variable >= 0) {
      axis[j.variable] = X.linear() * j.axis;
      origin[j.variable] = X.translation();
      X = X * jointMotion(j, q[j.variable]);
    }
  }
  X_BaseTool = X;
  for (int i = 0; i < kArmDof; ++i) {
    J.block<3, 1>(0, i) = axis[i].cross(X.translation() - origin[i]);
    J.block<3, 1>(3, i) = axis[i];
  }
}

Jacobian RobotModel::jacobian(const JointVector& q) const {
  Eigen::Isometry3d X;
  Jacobian J;
  toolPoseAndJacobian(q, X, J);
  return J;
}

Eigen::Matrix<double, 3, kArmDof> RobotModel::pointJacobian(const JointVector& q, int link,
                                                            const Eigen::Vector3d& p_Base) const {
  Eigen::Matrix<double, 3, kArmDof> Jp = Eigen::Matrix<double, 3, kArmDof>::Zero();
  const int last = link >= 0 ? link_last_arm_joint_[link] : -1;
  if (last < 0) return Jp;
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  for (int ji : chain_) {
    const auto& j = joints_[ji];
    X = X * j.X_ParentJoint;
    if (j.variable >= 0) {
      Jp.col(j.variable) = (X.linear() * j.axis).cross(p_Base - X.translation());
      if (j.variable == last) break;
      X = X * jointMotion(j, q[j.variable]);
    }
  }
  return Jp;
}

}  // namespace laserbt::motion
