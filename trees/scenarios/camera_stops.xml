<?xml version="1.0"?>
<!-- Failure case: the camera stops delivering frames in the middle of a jog. A frozen camera
     must never look like a still spot: the newest observation goes stale (0.2 s), the jog
     stops, and after the daemon's camera timeout (0.5 s) it faults: arm stopped, tree halted.
     When the camera is back, a reset and a start bring the interface back. -->
<scenario name="camera_stops" tree="../laser_interface.xml" seed="23" timeout="60">
  <description>Camera frozen mid-jog, then recovered.</description>
  <point button="z_plus" for="2.5"/>
  <expect_ran node="z_plus"/>
  <freeze_camera/>
  <expect_mode mode="faulted" within="1.0"/>
  <expect_error kind="camera" contains="camera"/>
  <expect_still for="3" settle="0.3"/>
  <!-- The user keeps dwelling on +z: a frozen camera shows nothing new, so nothing moves. -->
  <unfreeze_camera/>
  <look_away/>
  <daemon command="reset"/>
  <daemon command="start"/>
  <expect_mode mode="running" within="1.0"/>
  <mark name="back"/>
  <point button="z_plus" for="2.5"/>
  <expect_moved since="back" direction="0 0 1" min="0.02"/>
  <look_away/>
  <expect_still for="1" settle="0.5"/>
</scenario>
