<?xml version="1.0"?>
<!-- The paper's wooden-block task with the paper's interface alone: point at the block (the arm
     comes down over it, 2 cm above its top), align the gripper's yaw with the keyboard, lower
     it around the block, close, lift, point at the container (the arm carries the block over
     it) and open: the block drops into the container. -->
<scenario name="block_container" tree="../laser_interface.xml" world="../worlds/caregiver_world.xml"
          seed="61" timeout="150">
  <description>Wooden block into the container, with yaw alignment.</description>
  <point object="wooden_block" for="3.6"/>
  <look_away/>
  <expect_near object="wooden_block" offset="0 0 0.02" tolerance="0.02" settled="true" within="15"/>
  <!-- Yaw alignment: turn the gripper a little (the block stands at 0.4 rad). -->
  <mark name="align"/>
  <point button="yaw_plus" for="1.8"/>
  <look_away/>
  <expect_turned since="align" min="0.15" max="0.45"/>
  <!-- Down 4 cm: the tool tip to 1 cm above the block's bottom half. -->
  <mark name="down"/>
  <point button="z_minus" for="2.4"/>
  <look_away/>
  <expect_moved since="down" direction="0 0 -1" min="0.03" max="0.06"/>
  <point button="close_gripper" for="1.2"/>
  <expect_gripper state="holding" object="wooden_block" within="4"/>
  <mark name="up"/>
  <point button="z_plus" for="3.0"/>
  <look_away/>
  <expect_moved since="up" direction="0 0 1" min="0.04"/>
  <!-- Over the container (its floor is 0.16 m square). -->
  <!-- The user sees the container floor only near its far wall (the near wall hides the rest). -->
  <point object="container" offset="-0.05 0 -0.065" for="3.6"/>
  <look_away/>
  <expect_near object="container" offset="-0.05 0 0" axes="xy" tolerance="0.03" settled="true"
               within="20"/>
  <expect_gripper state="holding" object="wooden_block"/>
  <point button="open_gripper" for="1.2"/>
  <expect_gripper state="open" within="4"/>
  <expect_inside object="wooden_block" container="container" within="1"/>
  <look_away/>
  <expect_no_error/>
</scenario>
