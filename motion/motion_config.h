#pragma once
// The motion layer's tunable parameters from one small XML file, validated at load time:
//
//   <motion>
//     <collision robot_padding="0.005" box_padding="0" octree_padding="0.01"
//                grid_cell_size="0.08" gripper_position="-1" self_collision="true"/>
//     <planner name="RRTConnect" timeout="1.0" max_collision_checks="200000"
//              motion_resolution="0.01" try_direct_path="true" max_goal_configurations="4"
//              range="0" simplify="true" shortcut_attempts="100"
//              velocity_scale="1" acceleration_scale="1"/>
//     <twist watchdog_timeout="0.1" nominal_period="0.002" max_linear_speed="0.1"
//            max_angular_speed="0.5" singularity_slowdown_threshold="50"
//            singularity_halt_threshold="100" damping="0.05" joint_limit_margin="0.15"
//            joint_limit_stop="0.002" collision_slowdown_distance="0.05"
//            collision_stop_distance="0" velocity_scale="1" acceleration_scale="1"/>
//   </motion>
//
// Every element and attribute is optional; a missing one keeps the struct's documented default.
// Units as in the structs (metres, seconds, radians).

#include <string>

#include "motion/collision_world.h"
#include "motion/planner.h"
#include "motion/twist_controller.h"

namespace laserbt::motion {

struct MotionConfig {
  CollisionWorldParams collision;
  PlannerParams planner;
  TwistControllerParams twist;
};

/// Throws std::runtime_error "FILE:LINE: message" for unreadable files, malformed XML, unknown
/// elements or attributes, and values that are not numbers / booleans.
MotionConfig loadMotionConfig(const std::string& path);
MotionConfig parseMotionConfig(const std::string& xml, const std::string& source_name);

}  // namespace laserbt::motion
