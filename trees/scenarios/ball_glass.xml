<?xml version="1.0"?>
<!-- The paper's soft-ball task with the caregiver's "pick and place" routine
     (trees/routines/pick_and_place.xml): the user presses "pick+place", points at the ball (the
     arm picks it from above), then at the small glass (the arm carries it over the glass and
     lets go). The glass is as wide as the ball: the ball ends inside only if the pointing, the
     grasp and the motion are all accurate to a few millimetres. -->
<scenario name="ball_glass" tree="../laser_interface_extended.xml"
          world="../worlds/caregiver_world.xml" seed="81" timeout="120">
  <description>Soft ball into the small glass (precision).</description>
  <point button="pick_place" for="1.2"/>
  <point object="soft_ball" for="3.6"/>
  <expect_gripper state="holding" object="soft_ball" within="20"/>
  <expect_ran node="lift"/>
  <point object="small_glass" for="3.6"/>
  <look_away/>
  <expect_inside object="soft_ball" container="small_glass" within="20"/>
  <expect_gripper state="open"/>
  <expect_ran node="retreat"/>
  <expect_near object="small_glass" offset="0 0 0.15" tolerance="0.02" settled="true" within="10"/>
  <expect_no_error/>
</scenario>
