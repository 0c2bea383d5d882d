#pragma once
// A fake kinematic chain for the world tests: a gantry whose first three joints are the tool
// position (x, y, z) [m] in base_link, the fourth the tool yaw [rad]; joints 5 and 6 do
// nothing. The tool points down (a top grasp: tool z = -base z) and its jaws close along
// tool y = base y rotated by the yaw. One capsule: a column from the tool up to z = 0.8.

#include <Eigen/Geometry>

#include <chrono>
#include <vector>

#include "drivers/sim/world/arm_geometry.h"
#include "drivers/sim/world/sim_arm.h"

namespace laserbt::drivers::sim::world::testing {

inline Eigen::Isometry3d gantryTool(double x, double y, double z, double yaw) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  X.translation() = Eigen::Vector3d(x, y, z);
  return X;
}

inline void gantryGeometry(const std::vector<double>& q, ArmGeometry& out) {
  out.X_BaseTool = gantryTool(q[0], q[1], q[2], q[3]);
  out.links.resize(1);
  LinkCapsule& column = out.links[0];
  column.name = "column";
  column.radius = 0.02;
  const double bottom = q[2] + 0.06;  // above the jaws
  column.length = std::max(0.0, 0.8 - bottom);
  column.X_BaseLink = Eigen::Isometry3d::Identity();
  column.X_BaseLink.translation() = Eigen::Vector3d(q[0], q[1], bottom + column.length / 2);
}

inline SimArmParams gantryParams(std::vector<double> initial) {
  SimArmParams p;
  p.info.name = "gantry";
  p.info.joint_names = {"x", "y", "z", "yaw", "unused_5", "unused_6"};
  p.info.min_position = {-0.2, -0.8, 0.0, -3.0, -1.0, -1.0};
  p.info.max_position = {1.0, 0.8, 0.8, 3.0, 1.0, 1.0};
  p.info.max_velocity = {0.5, 0.5, 0.5, 1.0, 1.0, 1.0};
  p.info.max_acceleration = {2.0, 2.0, 2.0, 4.0, 4.0, 4.0};
  p.time_constant = std::chrono::milliseconds(20);
  p.initial_position = std::move(initial);
  return p;
}

}  // namespace laserbt::drivers::sim::world::testing
