<?xml version="1.0"?>
<!-- The reaching task of the paper's comparison (Torielli et al., RA-L 2024, laser vs head IMU):
     the user brings the gripper to three targets on the table, one after the other, with the
     laser interface's environment mode (3 s dwell within 4 cm, then a collision-free motion,
     top grasp). For each target the runner measures the time from the moment the user starts
     turning the head to it until the tool is at rest above it (target_N.time), and the final
     horizontal tool-to-target distance (target_N.error); total.time covers all three.
     The paper's laser figures: 26.9 +- 7.1 s for the task, 30 +- 5 mm final error. -->
<scenario name="reaching" tree="../laser_interface.xml" world="../worlds/reference_world.xml"
          seed="11" timeout="120">
  <description>Reach three table targets with the laser (environment mode).</description>
  <mark name="start"/>
  <!-- The targets are visited from the far side of the camera (+y) to its near side, so the
       arm resting at one target never hides the next one from the camera. -->
  <!-- Target 1: by the bottle. -->
  <mark name="t1"/>
  <point point="0.40 0.25 0.0" for="3.6"/>
  <look_away/>
  <expect_near point="0.40 0.25 0.0" axes="xy" tolerance="0.04" settled="true" within="20"
               since="t1" measure="target_1"/>
  <!-- Target 2: the middle of the table. -->
  <mark name="t2"/>
  <point point="0.50 0.0 0.0" for="3.6"/>
  <look_away/>
  <expect_near point="0.50 0.0 0.0" axes="xy" tolerance="0.04" settled="true" within="20"
               since="t2" measure="target_2"/>
  <!-- Target 3: beside the container. -->
  <mark name="t3"/>
  <point point="0.30 -0.32 0.0" for="3.6"/>
  <look_away/>
  <expect_near point="0.30 -0.32 0.0" axes="xy" tolerance="0.04" settled="true" within="20"
               since="t3" measure="target_3"/>
  <expect_near point="0.30 -0.32 0.0" axes="xy" tolerance="0.04" settled="true"
               since="start" measure="total"/>
  <expect_ran node="go_to_target"/>
  <expect_no_error/>
</scenario>
