<?xml version="1.0"?>
<!-- The paper keyboard of the reference system (Torielli et al., RA-L 2024): ten buttons of
     0.105 x 0.099 m in two columns by five rows, lying flat on the table beside the workspace.
     Schema: perception/keyboard_layout.h.
     Keyboard frame = sheet frame: origin at the sheet centre, x to the right and y up as the
     sheet is read, z out of the paper. The sheet is read by the user at the far table edge
     (x = 1.05, facing -x), so sheet +x is base +y and sheet +y is base -x: yaw = +90 degrees
     (the same pose and print as the simulated world's keyboard). Rows from the top:
     "+x -x", "+y -y", "+z -z", "+yaw -yaw", "open close". A button's width is along sheet x,
     its height along sheet y [m].
     plane_tolerance: points further than this from the paper plane are on no button [m]. -->
<keyboard name="paper_keyboard" plane_tolerance="0.03">
  <pose x="0.45" y="0.50" z="0.0" roll="0" pitch="0" yaw="1.5707963267948966"/>
  <button name="x_plus"        x="-0.0525" y="0.198"  width="0.105" height="0.099"/>
  <button name="x_minus"       x="0.0525"  y="0.198"  width="0.105" height="0.099"/>
  <button name="y_plus"        x="-0.0525" y="0.099"  width="0.105" height="0.099"/>
  <button name="y_minus"       x="0.0525"  y="0.099"  width="0.105" height="0.099"/>
  <button name="z_plus"        x="-0.0525" y="0.0"    width="0.105" height="0.099"/>
  <button name="z_minus"       x="0.0525"  y="0.0"    width="0.105" height="0.099"/>
  <button name="yaw_plus"      x="-0.0525" y="-0.099" width="0.105" height="0.099"/>
  <button name="yaw_minus"     x="0.0525"  y="-0.099" width="0.105" height="0.099"/>
  <button name="open_gripper"  x="-0.0525" y="-0.198" width="0.105" height="0.099"/>
  <button name="close_gripper" x="0.0525"  y="-0.198" width="0.105" height="0.099"/>
</keyboard>
