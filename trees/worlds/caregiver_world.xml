<?xml version="1.0"?>
<!-- The reference bench (reference_world.xml: same table, camera, user and objects) with the
     caregiver keyboard (../keyboards/caregiver_keyboard.xml) and a round loaf of bread that the
     beak gripper (0.08 m opening) can hold for cutting: 0.072 m across. The bottle, the ball and
     the glass stand elsewhere than on the reference bench so that neither the user nor the
     camera sees any keyboard button behind an object (the reference bench's bottle and glass
     hide parts of its keyboard from its camera), and the camera stands higher. Used by the
     scenarios of trees/laser_interface_extended.xml. Schema: drivers/sim/world/README.md. -->
<world name="caregiver">
  <!-- No initial_joints: the arm starts where the daemon puts it (motion's
       referenceHomeConfiguration for the reference arm, or the arm's default). -->
  <robot x="0" y="0" z="0" yaw="0" urdf="../../motion/models/assistive_arm.urdf"/>
  <table x_min="0.0" x_max="0.8" y_min="-0.6" y_max="0.6" top_z="0.0" thickness="0.03"
         floor_below="0.75" material="wood"/>
  <!-- D435-like, high on a pole at the keyboard's side of the table, looking across the
       keyboard to the workspace: the keyboard lies between the camera and the arm, so the arm
       never hides a button press (from the reference bench's pole at y = -0.9 the arm stands
       in front of the keyboard whenever it reaches across the table). -->
  <camera x="0.45" y="0.95" z="1.3" look_at="0.45 0.1 0.0"
          width="640" height="480" fx="615" fy="615" cx="320" cy="240" rate_hz="30"/>
  <!-- Seated at the far edge, head 0.45 m above the table top, facing -x. -->
  <user head="1.05 0.0 0.45" look_at="0.45 0.0 0.0" tremor="0.003"/>
  <!-- Fast (non-rendered) spot mode: position noise sigma per axis [m], dropout probability. -->
  <spot noise="0.002" dropout="0.0"/>
  <!-- The caregiver keyboard lies flat beside the workspace; its pose and buttons are the
       layout file's (the same file perception reads). -->
  <keyboard layout="../keyboards/caregiver_keyboard.xml" sheet_width="0.25" sheet_height="0.62"/>
  <!-- exposure 0.82: the camera runs as laserbt's should, white paper facing the lamp at 0.7 of
       the white level (0.82 * 0.85 * (0.3 + 0.7)), not just below clipping as an auto
       exposure would put it (perception/README.md, "Camera exposure"). -->
  <lighting ambient="0.3" key="0.7" key_position="0.6 -0.3 1.8" exposure="0.82"/>

  <!-- A round loaf standing on the table, held from above by its top 3 cm. -->
  <object name="bread" x="0.55" y="-0.24" z="0.0">
    <cylinder z="0.035" radius="0.036" length="0.07" material="plain" color="0.62 0.40 0.18"/>
  </object>
  <!-- Body and cap: grasped by the cap (0.032 m across) with a top grasp. -->
  <object name="bottle" x="0.45" y="-0.05" z="0.0">
    <cylinder z="0.1" radius="0.035" length="0.2" material="glossy" color="0.10 0.45 0.15"/>
    <cylinder z="0.2125" radius="0.016" length="0.025" material="plain" color="0.85 0.85 0.85"/>
  </object>
  <object name="wooden_block" x="0.62" y="0.04" z="0.025" yaw="0.4">
    <box size="0.05 0.05 0.05" material="wood"/>
  </object>
  <!-- An open box: a floor and four walls. -->
  <object name="container" x="0.30" y="-0.15" z="0.0" graspable="false">
    <box z="0.0025" size="0.16 0.16 0.005" material="plain" color="0.55 0.45 0.30"/>
    <box x="0.0775" z="0.035" size="0.005 0.16 0.07" material="plain" color="0.55 0.45 0.30"/>
    <box x="-0.0775" z="0.035" size="0.005 0.16 0.07" material="plain" color="0.55 0.45 0.30"/>
    <box y="0.0775" z="0.035" size="0.15 0.005 0.07" material="plain" color="0.55 0.45 0.30"/>
    <box y="-0.0775" z="0.035" size="0.15 0.005 0.07" material="plain" color="0.55 0.45 0.30"/>
  </object>
  <object name="soft_ball" x="0.70" y="-0.10" z="0.03">
    <sphere radius="0.03" material="cloth" color="0.90 0.80 0.25" color2="0.80 0.70 0.20"/>
  </object>
  <object name="small_glass" x="0.62" y="0.20" z="0.04">
    <cylinder radius="0.03" length="0.08" material="white"/>
  </object>
</world>
