<?xml version="1.0"?>
<!-- The daemon on the simulated reference world, as `laserbt run` does without a config:
       build/bin/laserbt run --config trees/config/sim.xml
     Schema: apps/daemon/README.md. The camera's params choose the world, the spot mode (fast:
     the spot from the laser ray with the detector's measured noise; rendered: rendered frames
     through the perception pipeline) and the seed of the simulated user and sensors. -->
<laserbt_daemon version="1">
  <devices>
    <camera source="sim">
      <param key="world" value="../worlds/reference_world.xml"/>
      <param key="spot_mode" value="fast"/>
      <param key="seed" value="1"/>
    </camera>
    <arm source="sim"/>
    <gripper source="sim"/>
  </devices>
  <tree file="../laser_interface.xml" autostart="true"/>
  <keyboard_layout file="../keyboards/paper_keyboard.xml"/>
  <rates tree_hz="50" control_hz="250" camera_timeout_s="0.5" command_timeout_s="0.1"/>
  <api listen="127.0.0.1:7411"/>
</laserbt_daemon>
