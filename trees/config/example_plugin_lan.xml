<?xml version="1.0"?>
<!-- As example_plugin.xml, but the control API listens on every interface, which requires a
     bearer token (requests without "Authorization: Bearer change-me" get 401). Change the token
     before using it on a shared network. -->
<laserbt_daemon version="1">
  <devices>
    <camera source="plugin" library="../../build/lib/liblaserbt_example_driver.so"/>
    <arm source="plugin" library="../../build/lib/liblaserbt_example_driver.so"/>
    <gripper source="plugin" library="../../build/lib/liblaserbt_example_driver.so"/>
  </devices>
  <tree file="daemon_idle.xml" autostart="true"/>
  <api listen="0.0.0.0:7411" token="change-me"/>
</laserbt_daemon>
