<?xml version="1.0"?>
<!-- Failure case: the user selects a spot the arm cannot reach. With the caregiver's
     whole-table variant of the interface (trees/laser_interface_whole_table.xml) every point
     of the table top is a target, and the far corner beside the keyboard (0.78, 0.58) lies
     beyond the arm's reach for a top grasp. The motion is refused before it starts, the daemon
     reports a planning error (and stops the arm), the user is told, nothing moves - and the
     interface keeps running: the next target is reached as usual. -->
<scenario name="unreachable" tree="../laser_interface_whole_table.xml" seed="51" timeout="60">
  <description>Pointing at an unreachable spot.</description>
  <point point="0.78 0.58 0.0" for="3.6"/>
  <expect_spot/>
  <expect_error kind="planning" contains="out of reach" within="1"/>
  <look_away/>
  <expect_still for="3"/>
  <!-- Refused at its start: never RUNNING. -->
  <expect_never_ran node="go_to_target"/>
  <expect_mode mode="running"/>
  <!-- The interface goes on. -->
  <point point="0.50 0.0 0.0" for="3.6"/>
  <look_away/>
  <expect_near point="0.50 0.0 0.0" axes="xy" tolerance="0.03" settled="true" within="15"/>
  <expect_ran node="go_to_target"/>
</scenario>
