<?xml version="1.0"?>
<!-- The paper's bread task with the caregiver's "hold" routine (trees/routines/hold_for_cutting.xml):
     the user presses "hold", points at the bread, the arm reaches it from above, grasps its top
     and holds it still while the user cuts with the healthy arm (looking at the bread, then
     away), until the user presses "release": the gripper opens and the arm backs off. -->
<scenario name="cut_bread" tree="../laser_interface_extended.xml"
          world="../worlds/caregiver_world.xml" seed="71" timeout="120">
  <description>Hold the bread for cutting, then release it.</description>
  <point button="hold" for="1.2"/>
  <point object="bread" for="3.6"/>
  <expect_gripper state="holding" object="bread" within="15"/>
  <expect_ran node="down_to_grasp"/>
  <!-- Cutting: the arm holds still, whatever the user looks at (but the release button). -->
  <expect_still for="4" settle="0.3"/>
  <look_away/>
  <expect_still for="4"/>
  <point object="bread" offset="0.05 0 0" for="4"/>
  <expect_still for="1"/>
  <expect_gripper state="holding" object="bread"/>
  <point button="release" for="1.2"/>
  <expect_gripper state="open" within="4"/>
  <look_away/>
  <!-- Backed off 8 cm above the bread. -->
  <expect_near object="bread" offset="0 0 0.08" tolerance="0.02" settled="true" within="10"/>
  <expect_ran node="back_off"/>
  <expect_no_error/>
</scenario>
