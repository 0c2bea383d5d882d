<?xml version="1.0"?>
<!-- Keyboard mode of the paper's interface: each jog button moves the tool the right way at
     0.025 m/s in the base frame while the spot rests on it (after the 1 s dwell), the yaw
     buttons turn it at 0.25 rad/s about its own axis, and the spot leaving a button stops the
     motion at once. Environment mode never triggers from the keyboard: it lies outside the
     workspace.
     The spot is on a button a little longer than each step's `for`: it enters the button
     before the head's turn ends and leaves it after the next turn began.
     World: the caregiver bench, whose keyboard carries the paper's ten buttons too. On the
     reference bench the bottle (0.32, 0.22, 0.225 m tall) hides part of the paper keyboard's
     x_minus button from the camera, so a hold there stops whenever the tremor moves the spot
     behind it - the right behaviour for a spot the camera cannot see, but not a jog test
     (see trees/worlds/caregiver_world.xml). -->
<scenario name="keyboard_jogs" tree="../laser_interface.xml" world="../worlds/caregiver_world.xml"
          seed="5" timeout="120">
  <description>Every paper jog button, held, then left.</description>
  <!-- From the home pose (tool at 0.4, 0, 0.3). -->
  <mark name="x0"/>
  <point button="x_minus" for="2.0"/>
  <look_away/>
  <expect_moved since="x0" direction="-1 0 0" min="0.02" max="0.045"/>
  <mark name="x1"/>
  <point button="x_plus" for="2.0"/>
  <look_away/>
  <expect_moved since="x1" direction="1 0 0" min="0.02" max="0.045"/>
  <!-- Then from the near side of the table, low. -->
  <point point="0.30 -0.32 0.0" for="3.6"/>
  <look_away/>
  <expect_near point="0.30 -0.32 0.0" axes="xy" tolerance="0.03" settled="true" within="15"/>
  <!-- +z for 3 s: 1 s dwell, then about 2 s at 0.025 m/s = 5 cm. -->
  <mark name="z0"/>
  <point button="z_plus" for="3.0"/>
  <expect_moved since="z0" direction="0 0 1" min="0.04" max="0.07"/>
  <!-- Leaving the button for the table beside it stops the jog at once: still within 0.3 s. -->
  <point point="0.45 0.30 0.0"/>
  <expect_still for="1.5" settle="0.3"/>
  <mark name="y0"/>
  <point button="y_plus" for="2.0"/>
  <look_away/>
  <expect_moved since="y0" direction="0 1 0" min="0.02" max="0.045"/>
  <mark name="y1"/>
  <point button="y_minus" for="2.0"/>
  <look_away/>
  <expect_moved since="y1" direction="0 -1 0" min="0.02" max="0.045"/>
  <mark name="z1"/>
  <point button="z_minus" for="2.0"/>
  <look_away/>
  <expect_moved since="z1" direction="0 0 -1" min="0.02" max="0.045"/>
  <mark name="w0"/>
  <point button="yaw_plus" for="3.0"/>
  <look_away/>
  <expect_turned since="w0" min="0.45" max="0.8"/>
  <expect_moved since="w0" direction="0 0 1" min="-0.005" max="0.005"/>
  <mark name="w1"/>
  <point button="yaw_minus" for="3.0"/>
  <look_away/>
  <expect_turned since="w1" min="-0.8" max="-0.45"/>
  <expect_still for="1"/>
  <expect_ran node="yaw_minus"/>
  <expect_never_ran node="open_gripper"/>
  <expect_gripper state="open"/>
  <expect_no_error/>
</scenario>
