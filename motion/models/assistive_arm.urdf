<?xml version="1.0"?>
<!--
  laserbt reference assistive arm: 6 revolute joints with a spherical wrist and a 1-DOF beak
  gripper. Metres, radians, REP-103 axes. base_link sits on the table top (z = 0).

  Geometry (the zero pose points straight up):
    base -> shoulder 0.275 m, upper arm 0.48 m, forearm (elbow -> wrist centre) 0.45 m,
    wrist centre -> flange 0.08 m, flange -> tool 0.14 m. The forearm is offset sideways by
    0.12 m at the elbow (along the elbow axis, as on UR- or Kinova-like arms) so that the
    elbow folds to 170 degrees past the upper arm: the tool reaches points close to the base.
    Joints 4, 5, 6 intersect at the wrist centre, which makes the inverse kinematics analytic.

  Collision shapes: URDF has no capsule, so each capsule is written as a <cylinder> plus two
  <sphere> elements of the same radius centred on the cylinder's end faces (what any URDF
  viewer draws as a capsule). laserbt's loader fuses such triples into one capsule; a sphere
  that caps no cylinder stays a sphere. Robot links use capsules and spheres only.

  Acceleration limits: URDF's <limit> has none; laserbt reads an extra `acceleration`
  attribute [rad/s^2 or m/s^2] from the same element (other URDF tools ignore it).

  Gripper: `gripper_joint` moves the left jaw by q (0..0.04 m) along +y, the right jaw mimics
  it with multiplier -1, so the opening between the jaws is 2 q (0..0.08 m). The `tool` frame
  sits between the jaw tips, z axis pointing out of the gripper.
-->
<robot name="laserbt_assistive_arm">
  <link name="base_link">
    <collision name="base_cyl"><origin xyz="0 0 0.09"/><geometry><cylinder radius="0.07" length="0.06"/></geometry></collision>
    <collision name="base_cap0"><origin xyz="0 0 0.06"/><geometry><sphere radius="0.07"/></geometry></collision>
    <collision name="base_cap1"><origin xyz="0 0 0.12"/><geometry><sphere radius="0.07"/></geometry></collision>
  </link>

  <joint name="joint1" type="revolute">
    <parent link="base_link"/><child link="link1"/>
    <origin xyz="0 0 0.15"/><axis xyz="0 0 1"/>
    <limit lower="-2.967" upper="2.967" velocity="1.3" effort="40" acceleration="3.0"/>
  </joint>
  <link name="link1">
    <collision><origin xyz="0 0 0.0625"/><geometry><cylinder radius="0.06" length="0.075"/></geometry></collision>
    <collision><origin xyz="0 0 0.025"/><geometry><sphere radius="0.06"/></geometry></collision>
    <collision><origin xyz="0 0 0.1"/><geometry><sphere radius="0.06"/></geometry></collision>
  </link>

  <joint name="joint2" type="revolute">
    <parent link="link1"/><child link="link2"/>
    <origin xyz="0 0 0.125"/><axis xyz="0 1 0"/>
    <limit lower="-2.094" upper="2.094" velocity="1.3" effort="40" acceleration="3.0"/>
  </joint>
  <link name="link2">
    <collision><origin xyz="0 0 0.24"/><geometry><cylinder radius="0.055" length="0.36"/></geometry></collision>
    <collision><origin xyz="0 0 0.06"/><geometry><sphere radius="0.055"/></geometry></collision>
    <collision><origin xyz="0 0 0.42"/><geometry><sphere radius="0.055"/></geometry></collision>
  </link>

  <joint name="joint3" type="revolute">
    <parent link="link2"/><child link="link3"/>
    <origin xyz="0 0.12 0.48"/><axis xyz="0 1 0"/>
    <limit lower="-2.967" upper="2.967" velocity="1.5" effort="20" acceleration="4.0"/>
  </joint>
  <link name="link3">
    <collision><origin xyz="0 0 0.14"/><geometry><cylinder radius="0.05" length="0.2"/></geometry></collision>
    <collision><origin xyz="0 0 0.04"/><geometry><sphere radius="0.05"/></geometry></collision>
    <collision><origin xyz="0 0 0.24"/><geometry><sphere radius="0.05"/></geometry></collision>
  </link>

  <joint name="joint4" type="revolute">
    <parent link="link3"/><child link="link4"/>
    <origin xyz="0 0 0.25"/><axis xyz="0 0 1"/>
    <limit lower="-2.967" upper="2.967" velocity="2.0" effort="10" acceleration="6.0"/>
  </joint>
  <link name="link4">
    <collision><origin xyz="0 0 0.08"/><geometry><cylinder radius="0.045" length="0.12"/></geometry></collision>
    <collision><origin xyz="0 0 0.02"/><geometry><sphere radius="0.045"/></geometry></collision>
    <collision><origin xyz="0 0 0.14"/><geometry><sphere radius="0.045"/></geometry></collision>
  </link>

  <joint name="joint5" type="revolute">
    <parent link="link4"/><child link="link5"/>
    <origin xyz="0 0 0.2"/><axis xyz="0 1 0"/>
    <limit lower="-2.094" upper="2.094" velocity="2.0" effort="10" acceleration="6.0"/>
  </joint>
  <link name="link5">
    <collision><origin xyz="0 0 0.0"/><geometry><sphere radius="0.045"/></geometry></collision>
  </link>

  <joint name="joint6" type="revolute">
    <parent link="link5"/><child link="link6"/>
    <origin xyz="0 0 0.08"/><axis xyz="0 0 1"/>
    <limit lower="-2.967" upper="2.967" velocity="2.5" effort="5" acceleration="8.0"/>
  </joint>
  <link name="link6">
    <collision><origin xyz="0 0 -0.03"/><geometry><cylinder radius="0.04" length="0.03"/></geometry></collision>
    <collision><origin xyz="0 0 -0.045"/><geometry><sphere radius="0.04"/></geometry></collision>
    <collision><origin xyz="0 0 -0.015"/><geometry><sphere radius="0.04"/></geometry></collision>
  </link>

  <joint name="gripper_mount" type="fixed">
    <parent link="link6"/><child link="gripper_base"/>
    <origin xyz="0 0 0"/>
  </joint>
  <link name="gripper_base">
    <!-- palm: a capsule across the jaw travel (along y) -->
    <collision><origin xyz="0 0 0.035" rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.03" length="0.1"/></geometry></collision>
    <collision><origin xyz="0 -0.05 0.035"/><geometry><sphere radius="0.03"/></geometry></collision>
    <collision><origin xyz="0 0.05 0.035"/><geometry><sphere radius="0.03"/></geometry></collision>
  </link>

  <joint name="gripper_joint" type="prismatic">
    <parent link="gripper_base"/><child link="left_jaw"/>
    <origin xyz="0 0 0.07"/><axis xyz="0 1 0"/>
    <limit lower="0.0" upper="0.04" velocity="0.1" effort="20" acceleration="0.5"/>
  </joint>
  <link name="left_jaw">
    <collision><origin xyz="0 0.012 0.04"/><geometry><cylinder radius="0.01" length="0.05"/></geometry></collision>
    <collision><origin xyz="0 0.012 0.015"/><geometry><sphere radius="0.01"/></geometry></collision>
    <collision><origin xyz="0 0.012 0.065"/><geometry><sphere radius="0.01"/></geometry></collision>
  </link>

  <joint name="right_jaw_joint" type="prismatic">
    <parent link="gripper_base"/><child link="right_jaw"/>
    <origin xyz="0 0 0.07"/><axis xyz="0 1 0"/>
    <limit lower="-0.04" upper="0.0" velocity="0.1" effort="20" acceleration="0.5"/>
    <mimic joint="gripper_joint" multiplier="-1" offset="0"/>
  </joint>
  <link name="right_jaw">
    <collision><origin xyz="0 -0.012 0.04"/><geometry><cylinder radius="0.01" length="0.05"/></geometry></collision>
    <collision><origin xyz="0 -0.012 0.015"/><geometry><sphere radius="0.01"/></geometry></collision>
    <collision><origin xyz="0 -0.012 0.065"/><geometry><sphere radius="0.01"/></geometry></collision>
  </link>

  <joint name="tool_joint" type="fixed">
    <parent link="gripper_base"/><child link="tool"/>
    <origin xyz="0 0 0.14"/>
  </joint>
  <link name="tool"/>
</robot>
