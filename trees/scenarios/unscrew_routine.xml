<?xml version="1.0"?>
<!-- The caregiver's "unscrew" routine (trees/routines/unscrew_cap.xml, as the extended tree
     configures it: 4 strokes of 1.5708 rad at 0.25 rad/s): with the jaws around the cap, one
     dwell on "unscrew" turns the cap a full turn - grip, turn a quarter, let go, turn back,
     four times - and ends holding it. Pressed again, "stop" ends it at once. -->
<scenario name="unscrew_routine" tree="../laser_interface_extended.xml"
          world="../worlds/caregiver_world.xml" seed="93" timeout="200">
  <description>Unscrew a cap by one turn in strokes; stop it with a button.</description>
  <point object="bottle" for="3.6"/>
  <look_away/>
  <expect_near object="bottle" offset="0 0 0.02" tolerance="0.02" settled="true" within="15"/>
  <!-- Jaws around the cap only, well above the body (a yaw may drift the tip by a millimetre). -->
  <point button="z_minus" for="1.6"/>
  <look_away/>
  <mark name="start"/>
  <point button="unscrew" for="1.2"/>
  <look_away/>
  <expect_gripper state="holding" object="bottle" max_opening="0.04" within="5"/>
  <expect_ran node="turn_cap"/>
  <!-- One full turn of the cap, anticlockwise seen from above; the wrist ends where it began. -->
  <expect_turned since="start" object="bottle" min="6.0" within="80"/>
  <!-- The last turn back with the jaws open, and the final grip. -->
  <wait for="12"/>
  <expect_turned since="start" object="bottle" min="6.0" max="6.6"/>
  <expect_gripper state="holding" object="bottle"/>
  <expect_turned since="start" min="-0.1" max="0.1"/>
  <expect_still for="1"/>
  <!-- Again, and stopped after a few seconds. -->
  <mark name="again"/>
  <point button="unscrew" for="1.2"/>
  <wait for="4"/>
  <point button="stop" for="1.2"/>
  <look_away/>
  <expect_still for="3" settle="0.3"/>
  <expect_turned since="again" object="bottle" min="0.2" max="1.6"/>
  <expect_no_error/>
</scenario>
