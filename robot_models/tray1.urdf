<?xml version="1.0"?>
<!--
  tray1 = the reference's "tray_mod" (cafe world), 0.33 kg.
  Body (shared by all trays): base plate 0.36 x 0.25 x 0.01 (z 0..0.01); long walls
  0.36 x 0.01 x 0.05 at y +-0.12; short walls 0.23 x 0.01 x 0.05 at x +-0.175; walls stand
  on the plate (z 0.01..0.06). Friction mu 1. One rigid body: a frame root link + a fixed body link of compound boxes.
  Handles: flat tabs 0.10 x 0.01 x 0.01 from x 0.172 to 0.272 (sticking out of the short
  walls), tab centre height z 0.055 (tab z 0.05..0.06, top flush with the wall tops);
  one end lip, at the -x end only (the left handle seen from the robot facing the tray):
  0.004 (x) x 0.01 (y) x 0.03 (z) at x -0.27 (outer face -0.272), hanging down from the tab
  top (z 0.03..0.06): the shape Table 5's thesis rows imply (robot_models/trays.yaml,
  docs/fidelity.md "Tray geometry"; until 2026-12-16 a 0.03 x 0.03 lip centred on the tab at
  both ends). Free tab length between wall (0.18) and lip (0.268); the +x tab ends free at
  0.272. The inertial block is kept (the lips' 6 cm3 are 0.4 % of the body's volume).
-->
<robot name="tray1">
  <material name="tray_colour"><color rgba="0.85 0.75 0.55 1"/></material>
  <!-- root = the tray frame: centre of the bottom face of the base plate, x along the
       long axis (handles at +-x), z up. Tiny mass at the origin so that PyBullet's
       base pose (getBasePositionAndOrientation) is exactly the tray frame. -->
  <link name="tray_link">
    <inertial><origin xyz="0 0 0"/><mass value="0.001"/><inertia ixx="1e-7" ixy="0" ixz="0" iyy="1e-7" iyz="0" izz="1e-7"/></inertial>
  </link>
  <joint name="tray_body_joint" type="fixed">
    <parent link="tray_link"/><child link="tray_body"/><origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <link name="tray_body">
    <!-- uniform density, total body mass 0.329 kg (+0.001 root = 0.33 kg) -->
    <inertial>
      <origin xyz="0 0 0.0175626" rpy="0 0 0"/>
      <mass value="0.329"/>
      <inertia ixx="0.00246767" ixy="0" ixz="0" iyy="0.00491626" iyz="0" izz="0.00717113"/>
    </inertial>
    <!-- base plate -->
    <visual><origin xyz="0 0 0.005" rpy="0 0 0"/><geometry><box size="0.36 0.25 0.01"/></geometry><material name="tray_colour"/></visual>
    <collision><origin xyz="0 0 0.005" rpy="0 0 0"/><geometry><box size="0.36 0.25 0.01"/></geometry></collision>
    <!-- long wall +y -->
    <visual><origin xyz="0 0.12 0.035" rpy="0 0 0"/><geometry><box size="0.36 0.01 0.05"/></geometry><material name="tray_colour"/></visual>
    <collision><origin xyz="0 0.12 0.035" rpy="0 0 0"/><geometry><box size="0.36 0.01 0.05"/></geometry></collision>
    <!-- long wall -y -->
    <visual><origin xyz="0 -0.12 0.035" rpy="0 0 0"/><geometry><box size="0.36 0.01 0.05"/></geometry><material name="tray_colour"/></visual>
    <collision><origin xyz="0 -0.12 0.035" rpy="0 0 0"/><geometry><box size="0.36 0.01 0.05"/></geometry></collision>
    <!-- short wall +x -->
    <visual><origin xyz="0.175 0 0.035" rpy="0 0 0"/><geometry><box size="0.01 0.23 0.05"/></geometry><material name="tray_colour"/></visual>
    <collision><origin xyz="0.175 0 0.035" rpy="0 0 0"/><geometry><box size="0.01 0.23 0.05"/></geometry></collision>
    <!-- short wall -x -->
    <visual><origin xyz="-0.175 0 0.035" rpy="0 0 0"/><geometry><box size="0.01 0.23 0.05"/></geometry><material name="tray_colour"/></visual>
    <collision><origin xyz="-0.175 0 0.035" rpy="0 0 0"/><geometry><box size="0.01 0.23 0.05"/></geometry></collision>
    <!-- tab +x -->
    <visual><origin xyz="0.222 0 0.055" rpy="0 0 0"/><geometry><box size="0.1 0.01 0.01"/></geometry><material name="tray_colour"/></visual>
    <collision><origin xyz="0.222 0 0.055" rpy="0 0 0"/><geometry><box size="0.1 0.01 0.01"/></geometry></collision>
    <!-- tab -x -->
    <visual><origin xyz="-0.222 0 0.055" rpy="0 0 0"/><geometry><box size="0.1 0.01 0.01"/></geometry><material name="tray_colour"/></visual>
    <collision><origin xyz="-0.222 0 0.055" rpy="0 0 0"/><geometry><box size="0.1 0.01 0.01"/></geometry></collision>
    <!-- end lip -x only (10 mm wide, hanging from the tab top down to z 0.03) -->
    <visual><origin xyz="-0.27 0 0.045" rpy="0 0 0"/><geometry><box size="0.004 0.01 0.03"/></geometry><material name="tray_colour"/></visual>
    <collision><origin xyz="-0.27 0 0.045" rpy="0 0 0"/><geometry><box size="0.004 0.01 0.03"/></geometry></collision>
    <contact>
      <lateral_friction value="1.0"/>
    </contact>
  </link>
</robot>
