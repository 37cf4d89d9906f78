<?xml version="1.0"?>
<!--
  tray2: raised bridge handles, 0.25 kg.
  Body (shared by all trays): base plate 0.36 x 0.25 x 0.01 (z 0..0.01); long walls
  0.36 x 0.01 x 0.05 at y +-0.12; short walls 0.23 x 0.01 x 0.05 at x +-0.175; walls stand
  on the plate (z 0.01..0.06). Friction mu 1. One rigid body: a frame root link + a fixed body link of compound boxes.
  Handles: over each short wall a bar 0.01 (x) x 0.10 (y) x 0.005 (z) centred at
  (+-0.175, 0, 0.0875), on two posts 0.01 x 0.01 x 0.025 at y +-0.045 standing on the wall
  top (z 0.06..0.085). Window under the bar: 0.08 wide (y), 0.025 high.
-->
<robot name="tray2">
  <material name="tray_colour"><color rgba="0.55 0.75 0.85 1"/></material>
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
    <!-- uniform density, total body mass 0.249 kg (+0.001 root = 0.25 kg) -->
    <inertial>
      <origin xyz="0 0 0.0177152" rpy="0 0 0"/>
      <mass value="0.249"/>
      <inertia ixx="0.00188787" ixy="0" ixz="0" iyy="0.00359447" iyz="0" izz="0.00530707"/>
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
    <!-- bridge bar +x -->
    <visual><origin xyz="0.175 0 0.0875" rpy="0 0 0"/><geometry><box size="0.01 0.1 0.005"/></geometry><material name="tray_colour"/></visual>
    <collision><origin xyz="0.175 0 0.0875" rpy="0 0 0"/><geometry><box size="0.01 0.1 0.005"/></geometry></collision>
    <!-- bridge bar -x -->
    <visual><origin xyz="-0.175 0 0.0875" rpy="0 0 0"/><geometry><box size="0.01 0.1 0.005"/></geometry><material name="tray_colour"/></visual>
    <collision><origin xyz="-0.175 0 0.0875" rpy="0 0 0"/><geometry><box size="0.01 0.1 0.005"/></geometry></collision>
    <!-- post +x +y -->
    <visual><origin xyz="0.175 0.045 0.0725" rpy="0 0 0"/><geometry><box size="0.01 0.01 0.025"/></geometry><material name="tray_colour"/></visual>
    <collision><origin xyz="0.175 0.045 0.0725" rpy="0 0 0"/><geometry><box size="0.01 0.01 0.025"/></geometry></collision>
    <!-- post +x -y -->
    <visual><origin xyz="0.175 -0.045 0.0725" rpy="0 0 0"/><geometry><box size="0.01 0.01 0.025"/></geometry><material name="tray_colour"/></visual>
    <collision><origin xyz="0.175 -0.045 0.0725" rpy="0 0 0"/><geometry><box size="0.01 0.01 0.025"/></geometry></collision>
    <!-- post -x +y -->
    <visual><origin xyz="-0.175 0.045 0.0725" rpy="0 0 0"/><geometry><box size="0.01 0.01 0.025"/></geometry><material name="tray_colour"/></visual>
    <collision><origin xyz="-0.175 0.045 0.0725" rpy="0 0 0"/><geometry><box size="0.01 0.01 0.025"/></geometry></collision>
    <!-- post -x -y -->
    <visual><origin xyz="-0.175 -0.045 0.0725" rpy="0 0 0"/><geometry><box size="0.01 0.01 0.025"/></geometry><material name="tray_colour"/></visual>
    <collision><origin xyz="-0.175 -0.045 0.0725" rpy="0 0 0"/><geometry><box size="0.01 0.01 0.025"/></geometry></collision>
    <contact>
      <lateral_friction value="1.0"/>
    </contact>
  </link>
</robot>
