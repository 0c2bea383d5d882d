<?xml version="1.0"?>
<!-- Failure case: the spot rests right on the edge between the +z and -z buttons, so head
     tremor and spot noise carry it from one to the other several times a second. A press needs
     1 s on one button without the spot being seen elsewhere, and a hold stops the moment the
     spot is seen off its button: the flickering spot may press +z now and then when it stays
     a full second on that side (the smoothed spot sits a millimetre inside +z), but each jog
     stops at the next crossing, so the arm creeps by millimetres at most and never runs on.
     -z (where the spot never stays a second) is never pressed. The same dwell 2 cm inside +z
     presses it and jogs steadily.
     (The edge between two buttons, not the keyboard's outer edge: on the reference bench the
     small glass hides the outer strip of +z from the camera.) -->
<scenario name="button_flicker" tree="../laser_interface.xml" seed="31" timeout="60">
  <description>Spot flickering across a button edge.</description>
  <!-- Park the arm on the near side first: at home its gripper stands between the camera and
       part of the keyboard. -->
  <point point="0.30 -0.32 0.0" for="3.6"/>
  <look_away/>
  <expect_near point="0.30 -0.32 0.0" axes="xy" tolerance="0.03" settled="true" within="15"/>
  <!-- z_plus spans base y 0.395..0.500 and z_minus 0.500..0.605 (centres 0.4475, 0.5525). -->
  <mark name="edge"/>
  <point button="z_plus" offset="0 0.0525 0" for="5"/>
  <expect_spot/>
  <expect_moved since="edge" direction="0 0 1" min="-0.002" max="0.01"/>
  <expect_still for="2"/>
  <expect_moved since="edge" direction="0 0 1" min="-0.002" max="0.01"/>
  <expect_never_ran node="z_minus"/>
  <look_away for="1"/>
  <mark name="inside"/>
  <point button="z_plus" offset="0 0.0325 0" for="2.5"/>
  <expect_spot/>
  <expect_ran node="z_plus"/>
  <expect_moved since="inside" direction="0 0 1" min="0.03"/>
  <look_away/>
  <expect_still for="1" settle="0.5"/>
</scenario>
