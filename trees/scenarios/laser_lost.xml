<?xml version="1.0"?>
<!-- Failure case: the laser is lost in the middle of a jog (the user looks up, or the laser
     leaves the camera's view). No spot means no press: the +z jog must stop at once (the
     button's dropout tolerance is 0.2 s, the control loop's command timeout 0.1 s), and nothing
     may start while no spot is seen. -->
<scenario name="laser_lost" tree="../laser_interface.xml" seed="21" timeout="60">
  <description>Laser lost mid-jog.</description>
  <mark name="start"/>
  <point button="z_plus" for="2.5"/>
  <!-- The jog is running. -->
  <expect_ran node="z_plus"/>
  <expect_moved since="start" direction="0 0 1" min="0.02"/>
  <mark name="lost"/>
  <look_away/>
  <!-- Stopped within half a second of the spot leaving the button, and stays still. -->
  <expect_still for="3" settle="0.5"/>
  <expect_moved since="lost" direction="0 0 1" max="0.02"/>
  <off_table for="3"/>
  <expect_still for="2"/>
  <expect_never_ran node="go_to_target"/>
  <expect_mode mode="running"/>
  <expect_no_error/>
</scenario>
