<?xml version="1.0"?>
<!-- A motion config that changes a few parameters (fixture for motion_config_test). -->
<motion>
  <collision octree_padding="0.02" self_collision="false"/>
  <planner name="BiTRRT" timeout="0.5" max_collision_checks="5000" try_direct_path="false"/>
  <twist watchdog_timeout="0.25"
         singularity_slowdown_threshold="30" singularity_halt_threshold="60"/>
</motion>
