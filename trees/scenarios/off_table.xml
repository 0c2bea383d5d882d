<?xml version="1.0"?>
<!-- Failure case: the user points off the table (the floor beside it: no spot), then at the
     table outside the workspace (a spot, but not a target), then into the air. Nothing may move
     and no motion may even be planned. -->
<scenario name="off_table" tree="../laser_interface.xml" seed="41" timeout="60">
  <description>Pointing off the table and outside the workspace.</description>
  <off_table for="5"/>
  <expect_still for="1"/>
  <!-- On the table, near the robot's base corner: x 0.05 < 0.15, outside the workspace. -->
  <point point="0.05 -0.50 0.0" for="5"/>
  <expect_still for="1"/>
  <look_away for="4"/>
  <expect_still for="1"/>
  <expect_never_ran node="go_to_target"/>
  <expect_never_ran node="TwistJog"/>
  <expect_gripper state="open"/>
  <expect_no_error/>
</scenario>
