<?xml version="1.0"?>
<!-- A caregiver's keyboard: the paper's ten buttons plus what caregivers add (go home, slow mode,
     a 1 cm step down, stop, pitch, and buttons that start assisted routines). Used by
     trees/laser_interface_extended.xml and trees/worlds/caregiver_world.xml.
     Schema: perception/keyboard_layout.h. Like the paper keyboard it lies flat on the table
     beside the workspace (base y 0.36..0.60, outside the target workspace y <= 0.35), read by
     the user at the far table edge: sheet +x is base +y, sheet +y is base -x (yaw = 90 deg).
     Three columns by seven rows of 0.08 x 0.085 m buttons (a button's width is along sheet x,
     its height along sheet y [m]); rows from the top as the user reads them. -->
<keyboard name="caregiver_keyboard" plane_tolerance="0.03">
  <pose x="0.42" y="0.48" z="0.0" roll="0" pitch="0" yaw="1.5707963267948966"/>
  <button name="x_plus"        x="-0.08" y="0.255"  width="0.08" height="0.085"/>
  <button name="x_minus"       x="0.0"   y="0.255"  width="0.08" height="0.085"/>
  <button name="go_home"       x="0.08"  y="0.255"  width="0.08" height="0.085" label="home"/>
  <button name="y_plus"        x="-0.08" y="0.17"   width="0.08" height="0.085"/>
  <button name="y_minus"       x="0.0"   y="0.17"   width="0.08" height="0.085"/>
  <button name="slow_mode"     x="0.08"  y="0.17"   width="0.08" height="0.085" label="slow"/>
  <button name="z_plus"        x="-0.08" y="0.085"  width="0.08" height="0.085"/>
  <button name="z_minus"       x="0.0"   y="0.085"  width="0.08" height="0.085"/>
  <button name="step_down"     x="0.08"  y="0.085"  width="0.08" height="0.085" label="-1cm"/>
  <button name="yaw_plus"      x="-0.08" y="0.0"    width="0.08" height="0.085"/>
  <button name="yaw_minus"     x="0.0"   y="0.0"    width="0.08" height="0.085"/>
  <button name="stop"          x="0.08"  y="0.0"    width="0.08" height="0.085" label="STOP"/>
  <button name="pitch_plus"    x="-0.08" y="-0.085" width="0.08" height="0.085" label="+pitch"/>
  <button name="pitch_minus"   x="0.0"   y="-0.085" width="0.08" height="0.085" label="-pitch"/>
  <button name="bring_closer"  x="0.08"  y="-0.085" width="0.08" height="0.085" label="closer"/>
  <button name="open_gripper"  x="-0.08" y="-0.17"  width="0.08" height="0.085"/>
  <button name="close_gripper" x="0.0"   y="-0.17"  width="0.08" height="0.085"/>
  <button name="hold"          x="0.08"  y="-0.17"  width="0.08" height="0.085" label="hold"/>
  <button name="unscrew"       x="-0.08" y="-0.255" width="0.08" height="0.085" label="unscrew"/>
  <button name="pick_place"    x="0.0"   y="-0.255" width="0.08" height="0.085" label="pick+place"/>
  <button name="release"       x="0.08"  y="-0.255" width="0.08" height="0.085" label="release"/>
</keyboard>
