<?xml version="1.0"?>
<!-- The paper's bottle task: reach the bottle, grasp it by the cap, bring it closer to the
     user, turn it in yaw to unscrew (the user would hold the body), screw it back, and put it
     down. Environment mode reaches the cap from above, the keyboard lowers the jaws around it
     and closes them, the caregiver's "closer" button runs the bring-closer routine, the yaw
     buttons turn it, and opening the gripper sets it down on the table below. -->
<scenario name="bottle" tree="../laser_interface_extended.xml"
          world="../worlds/caregiver_world.xml" seed="91" timeout="150">
  <description>Bottle: grasp by the cap, bring closer, unscrew and screw back, put down.</description>
  <point object="bottle" for="3.6"/>
  <look_away/>
  <expect_near object="bottle" offset="0 0 0.02" tolerance="0.02" settled="true" within="15"/>
  <!-- Lower the jaws around the cap (0.025 m tall, 0.032 m across) but not down to the body
       (0.07 m across): 3 to 4 cm. -->
  <mark name="down"/>
  <point button="z_minus" for="2.0"/>
  <look_away/>
  <expect_moved since="down" direction="0 0 -1" min="0.03" max="0.042"/>
  <point button="close_gripper" for="1.2"/>
  <!-- By the cap (0.032 m), not the body (0.07 m). -->
  <expect_gripper state="holding" object="bottle" max_opening="0.04" within="4"/>
  <!-- Bring it closer: to 0.7, 0, 0.25, upright. -->
  <point button="bring_closer" for="1.2"/>
  <look_away/>
  <expect_near point="0.7 0 0.25" tolerance="0.02" settled="true" within="20"/>
  <expect_gripper state="holding" object="bottle"/>
  <!-- Unscrew: yaw -0.25 rad/s about the tool axis (pointing down) turns the bottle
       anticlockwise seen from above. -->
  <mark name="unscrew"/>
  <point button="yaw_minus" for="4"/>
  <look_away/>
  <expect_turned since="unscrew" object="bottle" min="0.6" max="1.3"/>
  <!-- And screw it back. -->
  <point button="yaw_plus" for="4"/>
  <look_away/>
  <expect_turned since="unscrew" object="bottle" min="-0.25" max="0.25"/>
  <expect_still for="1"/>
  <!-- Put it down: it drops the few centimetres to the table and stands there. -->
  <point button="open_gripper" for="1.2"/>
  <expect_gripper state="open" within="4"/>
  <look_away/>
  <expect_ran node="to_user"/>
  <expect_no_error/>
</scenario>
