<?xml version="1.0"?>
<!-- laserbt run on the example driver plugin (drivers/plugins/example), built into build/lib.
     Schema: apps/daemon/README.md. Relative paths are relative to this file.
       build/bin/laserbt run --config trees/config/example_plugin.xml -->
<laserbt_daemon version="1">
  <devices>
    <camera source="plugin" library="../../build/lib/liblaserbt_example_driver.so">
      <param key="rate_hz" value="30"/>
    </camera>
    <arm source="plugin" library="../../build/lib/liblaserbt_example_driver.so">
      <param key="velocity_timeout_s" value="0.1"/>
    </arm>
    <gripper source="plugin" library="../../build/lib/liblaserbt_example_driver.so"/>
  </devices>
  <tree file="daemon_idle.xml"/>
  <keyboard_layout file="../keyboards/paper_keyboard.xml"/>
  <rates tree_hz="50" control_hz="250" camera_timeout_s="0.5"/>
  <api listen="127.0.0.1:7411"/>
  <run_log file="/tmp/laserbt_run.jsonl"/>
</laserbt_daemon>
