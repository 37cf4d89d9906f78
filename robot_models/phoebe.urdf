<?xml version="1.0"?>
<!--
  Phoebe: PeopleBot base + two Cyton Gamma 1500 arms + pan-tilt Xtion + Hokuyo.
  Hand-written primitive model for PyBullet / Pinocchio (waiter project).
  Numbers from shared/reference/original_setup.md. Frames: x forward, y left, z up.

  Notes
  * base_footprint is the floor-level root (tiny mass so PyBullet does not treat it as
    static). Wheels and casters hang from base_footprint so that their lowest points are
    at z = 0 of base_footprint (the body is on base_link, z +0.0012).
  * Drive wheels: visual cylinder r 0.095 x 0.05, but the COLLISION shape is a sphere
    r 0.095 at the wheel centre. Bullet touches a cylinder on the floor at a single
    point on one of its rims (and ~1 mm above its true radius), which moves the
    effective track width between 0.31 and 0.41 m and the load between the wheels; a
    sphere touches exactly below the axle, so the kinematics are the nominal ones
    (r 0.095, separation 0.36). Side effect: it sticks out 7 cm beyond the wheel faces
    at axle height. Wheel friction 1.0, caster friction 0.02.
  * Mount rpy use the exact value pi/2 = 1.5707963267948966 (the reference's 1.5708):
    with the rounded value the left/right mirror symmetry is only good to ~1e-5.
  * Mirror rule (thesis): left q = [-r1, r2, -r3, r4, -r5, r6, -r7] for right q r1..r7.
    With the two reference mounts, reflecting the right arm across the base xz-plane
    (S = diag(1,-1,1)) maps the right mount frame to the left one composed with a
    reflection of the arm-local x axis (M = diag(-1,1,1)): S R_right = R_left M.
    A chain that is literally identical is therefore NOT an exact mirror image (its
    joint offsets have non-zero local-x components; ee position error up to ~7 mm).
    The LEFT chain below is the right chain reflected by M: every joint/link offset has
    its local x component negated, the revolute axes stay the same (M Rot(a,q) M =
    Rot(Ma,-q): roll/yaw axes z and -y give -q, pitch axes +-x give +q, which is exactly
    the thesis rule), and the prismatic finger axes become (-1 0 0), so the same finger
    q opens/closes both grippers alike. Then for every arm link
    T_left(mirror(q)) = S T_right(q) M  (see waiter_cli/kinematics/phoebe.py).
  * Grippers: finger2 mimics finger1 with multiplier -1 (PyBullet ignores <mimic>; the
    simulator drives finger2 to -q1). Gap between finger origins = 0.0231 - 2 q1.
    The finger pads (0.010 x 0.02 x 0.031) are shifted 1 mm outward from the finger
    origins, so the gap between the inner faces is 0.0151 - 2 q1:
    open q1 = -0.01 -> 35.1 mm, faces meet at q1 = 0.00755. Limits [-0.011, 0.0075].
  * xtion_link / hokuyo_link / ee links have no collision shapes (sensor rays and the
    camera must not hit them).
-->
<robot name="phoebe">
  <material name="grey"><color rgba="0.55 0.55 0.58 1"/></material>
  <material name="dark"><color rgba="0.15 0.15 0.17 1"/></material>
  <material name="black"><color rgba="0.05 0.05 0.05 1"/></material>
  <material name="red"><color rgba="0.75 0.15 0.12 1"/></material>
  <material name="white"><color rgba="0.92 0.92 0.9 1"/></material>
  <material name="blue"><color rgba="0.15 0.3 0.7 1"/></material>
  <material name="orange"><color rgba="0.95 0.5 0.1 1"/></material>
  <link name="base_footprint">
    <inertial><origin xyz="0 0 0"/><mass value="0.05"/><inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0001" iyz="0" izz="0.0001"/></inertial>
  </link>
  <joint name="base_footprint_joint" type="fixed">
    <parent link="base_footprint"/><child link="base_link"/><origin xyz="0 0 0.0012" rpy="0 0 0"/>
  </joint>
  <link name="base_link">
    <!-- composite inertia of the 7 boxes below, total 12 kg -->
    <inertial><origin xyz="-0.0621875 0 0.393021"/><mass value="12"/><inertia ixx="1.83844" ixy="0" ixz="0" iyy="1.8513" iyz="0" izz="0.254862"/></inertial>
    <!-- the batteries sit at the rear so that the rear caster carries load (robot COM about
         4 cm behind the wheel axle with the arms down) instead of the base teetering -->
    <!-- body box -->
    <visual><origin xyz="-0.037 0 0.125" rpy="0 0 0"/><geometry><box size="0.36 0.29 0.18"/></geometry><material name="red"/></visual>
    <collision><origin xyz="-0.037 0 0.125" rpy="0 0 0"/><geometry><box size="0.36 0.29 0.18"/></geometry></collision>
    <!-- left column -->
    <visual><origin xyz="-0.015 0.175 0.5925" rpy="0 0 0"/><geometry><box size="0.06 0.04 0.755"/></geometry><material name="dark"/></visual>
    <collision><origin xyz="-0.015 0.175 0.5925" rpy="0 0 0"/><geometry><box size="0.06 0.04 0.755"/></geometry></collision>
    <!-- right column -->
    <visual><origin xyz="-0.015 -0.175 0.5925" rpy="0 0 0"/><geometry><box size="0.06 0.04 0.755"/></geometry><material name="dark"/></visual>
    <collision><origin xyz="-0.015 -0.175 0.5925" rpy="0 0 0"/><geometry><box size="0.06 0.04 0.755"/></geometry></collision>
    <!-- upper frame -->
    <visual><origin xyz="-0.015 0 1.01" rpy="0 0 0"/><geometry><box size="0.06 0.39 0.08"/></geometry><material name="dark"/></visual>
    <collision><origin xyz="-0.015 0 1.01" rpy="0 0 0"/><geometry><box size="0.06 0.39 0.08"/></geometry></collision>
    <!-- top plate -->
    <visual><origin xyz="-0.05 0 1.07875" rpy="0 0 0"/><geometry><box size="0.3 0.3 0.0575"/></geometry><material name="red"/></visual>
    <collision><origin xyz="-0.05 0 1.07875" rpy="0 0 0"/><geometry><box size="0.3 0.3 0.0575"/></geometry></collision>
    <!-- arm-mount block -->
    <visual><origin xyz="0.1025 0 0.82" rpy="0 0 0"/><geometry><box size="0.175 0.324 0.2"/></geometry><material name="dark"/></visual>
    <collision><origin xyz="0.1025 0 0.82" rpy="0 0 0"/><geometry><box size="0.175 0.324 0.2"/></geometry></collision>
  </link>
  <link name="left_wheel_link">
    <inertial><origin xyz="0 0 0"/><mass value="0.4"/><inertia ixx="0.000985833" ixy="0" ixz="0" iyy="0.001805" iyz="0" izz="0.000985833"/></inertial>
    <visual><origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.095" length="0.05"/></geometry><material name="black"/></visual>
    <collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.095"/></geometry></collision>
    <contact><lateral_friction value="1"/></contact>
  </link>
  <joint name="left_wheel_joint" type="continuous">
    <parent link="base_footprint"/><child link="left_wheel_link"/><origin xyz="0 0.18 0.095" rpy="0 0 0"/>
    <axis xyz="0 1 0"/><limit effort="1.5" velocity="25"/><dynamics damping="0" friction="0"/>
  </joint>
  <link name="right_wheel_link">
    <inertial><origin xyz="0 0 0"/><mass value="0.4"/><inertia ixx="0.000985833" ixy="0" ixz="0" iyy="0.001805" iyz="0" izz="0.000985833"/></inertial>
    <visual><origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.095" length="0.05"/></geometry><material name="black"/></visual>
    <collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.095"/></geometry></collision>
    <contact><lateral_friction value="1"/></contact>
  </link>
  <joint name="right_wheel_joint" type="continuous">
    <parent link="base_footprint"/><child link="right_wheel_link"/><origin xyz="0 -0.18 0.095" rpy="0 0 0"/>
    <axis xyz="0 1 0"/><limit effort="1.5" velocity="25"/><dynamics damping="0" friction="0"/>
  </joint>
  <!-- casters: the front one is raised 0.5 mm (z 0.0205) so that, with the centre of mass
       behind the axle, the base rests level and statically determinate on the two wheels
       and the rear caster (a rigid 4-point base otherwise teeters or lets the casters
       take the load off the wheels); it touches down if the COM moves ahead of the axle -->
  <link name="front_caster_link">
    <inertial><origin xyz="0 0 0"/><mass value="0.05"/><inertia ixx="8e-06" ixy="0" ixz="0" iyy="8e-06" iyz="0" izz="8e-06"/></inertial>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.02"/></geometry><material name="black"/></visual>
    <collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.02"/></geometry></collision>
    <contact><lateral_friction value="0.02"/><rolling_friction value="0"/><spinning_friction value="0"/></contact>
  </link>
  <joint name="front_caster_joint" type="fixed">
    <parent link="base_footprint"/><child link="front_caster_link"/><origin xyz="0.206 0 0.0205" rpy="0 0 0"/>
  </joint>
  <link name="rear_caster_link">
    <inertial><origin xyz="0 0 0"/><mass value="0.05"/><inertia ixx="8e-06" ixy="0" ixz="0" iyy="8e-06" iyz="0" izz="8e-06"/></inertial>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.02"/></geometry><material name="black"/></visual>
    <collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.02"/></geometry></collision>
    <contact><lateral_friction value="0.02"/><rolling_friction value="0"/><spinning_friction value="0"/></contact>
  </link>
  <joint name="rear_caster_joint" type="fixed">
    <parent link="base_footprint"/><child link="rear_caster_link"/><origin xyz="-0.29 0 0.02" rpy="0 0 0"/>
  </joint>
  <!-- ================= right arm ================= -->
  <link name="right_arm_base_link">
    <inertial><origin xyz="0 0 0.0375"/><mass value="0.3"/><inertia ixx="0.000780625" ixy="0" ixz="0" iyy="0.000733525" iyz="0" izz="0.0012329"/></inertial>
    <visual><origin xyz="0 0 0.0375" rpy="0 0 0"/><geometry><box size="0.154 0.16 0.075"/></geometry><material name="white"/></visual>
    <collision><origin xyz="0 0 0.0375" rpy="0 0 0"/><geometry><box size="0.154 0.16 0.075"/></geometry></collision>
  </link>
  <joint name="right_arm_mount_joint" type="fixed">
    <parent link="base_link"/><child link="right_arm_base_link"/><origin xyz="0.067 -0.162 0.8" rpy="1.5707963267948966 -1.5707963267948966 0"/>
  </joint>
  <link name="right_arm_shoulder_roll_link">
    <inertial><origin xyz="0.01 0 0.06"/><mass value="0.2"/><inertia ixx="0.000237083" ixy="0" ixz="0" iyy="0.000147483" iyz="0" izz="0.000243733"/></inertial>
    <visual><origin xyz="0.01 0 0.06" rpy="0 0 0"/><geometry><box size="0.068 0.1 0.065"/></geometry><material name="white"/></visual>
    <collision><origin xyz="0.01 0 0.06" rpy="0 0 0"/><geometry><box size="0.068 0.1 0.065"/></geometry></collision>
  </link>
  <joint name="right_arm_shoulder_roll_joint" type="revolute">
    <parent link="right_arm_base_link"/><child link="right_arm_shoulder_roll_link"/><origin xyz="0 0 0.05315" rpy="0 0 0"/>
    <axis xyz="0 0 1"/><limit lower="-2.618" upper="2.618" effort="100" velocity="1"/><dynamics damping="0.05" friction="0"/>
  </joint>
  <link name="right_arm_shoulder_pitch_link">
    <inertial><origin xyz="-0.011 -0.01 0.063"/><mass value="0.2"/><inertia ixx="0.000242" ixy="0" ixz="0" iyy="0.000242" iyz="0" izz="0.000242"/></inertial>
    <visual><origin xyz="-0.011 -0.01 0.063" rpy="0 0 0"/><geometry><sphere radius="0.055"/></geometry><material name="grey"/></visual>
    <collision><origin xyz="-0.011 -0.01 0.063" rpy="0 0 0"/><geometry><sphere radius="0.055"/></geometry></collision>
  </link>
  <joint name="right_arm_shoulder_pitch_joint" type="revolute">
    <parent link="right_arm_shoulder_roll_link"/><child link="right_arm_shoulder_pitch_link"/><origin xyz="0.0205 0 0.12435" rpy="0 0 0"/>
    <axis xyz="1 0 0"/><limit lower="-1.8326" upper="1.8326" effort="100" velocity="1"/><dynamics damping="0.05" friction="0"/>
  </joint>
  <link name="right_arm_shoulder_yaw_link">
    <inertial><origin xyz="0.009 0.0103 0.058"/><mass value="0.2"/><inertia ixx="0.000242" ixy="0" ixz="0" iyy="0.000242" iyz="0" izz="0.000242"/></inertial>
    <visual><origin xyz="0.009 0.0103 0.058" rpy="0 0 0"/><geometry><sphere radius="0.055"/></geometry><material name="white"/></visual>
    <collision><origin xyz="0.009 0.0103 0.058" rpy="0 0 0"/><geometry><sphere radius="0.055"/></geometry></collision>
  </link>
  <joint name="right_arm_shoulder_yaw_joint" type="revolute">
    <parent link="right_arm_shoulder_pitch_link"/><child link="right_arm_shoulder_yaw_link"/><origin xyz="-0.0215 -0.0205 0.1255" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/><limit lower="-1.8326" upper="1.8326" effort="100" velocity="1"/><dynamics damping="0.05" friction="0"/>
  </joint>
  <link name="right_arm_elbow_pitch_link">
    <inertial><origin xyz="-0.0086 -0.009 0.0487"/><mass value="0.18"/><inertia ixx="0.0002178" ixy="0" ixz="0" iyy="0.0002178" iyz="0" izz="0.0002178"/></inertial>
    <visual><origin xyz="-0.0086 -0.009 0.0487" rpy="0 0 0"/><geometry><sphere radius="0.055"/></geometry><material name="grey"/></visual>
    <collision><origin xyz="-0.0086 -0.009 0.0487" rpy="0 0 0"/><geometry><sphere radius="0.055"/></geometry></collision>
  </link>
  <joint name="right_arm_elbow_pitch_joint" type="revolute">
    <parent link="right_arm_shoulder_yaw_link"/><child link="right_arm_elbow_pitch_link"/><origin xyz="0.018 0.0206 0.1158" rpy="0 0 0"/>
    <axis xyz="1 0 0"/><limit lower="-1.8326" upper="1.8326" effort="100" velocity="1"/><dynamics damping="0.05" friction="0"/>
  </joint>
  <link name="right_arm_elbow_yaw_link">
    <inertial><origin xyz="0.0131 0.009 0.0359"/><mass value="0.15"/><inertia ixx="0.00015" ixy="0" ixz="0" iyy="0.00015" iyz="0" izz="0.00015"/></inertial>
    <visual><origin xyz="0.0131 0.009 0.0359" rpy="0 0 0"/><geometry><sphere radius="0.05"/></geometry><material name="white"/></visual>
    <collision><origin xyz="0.0131 0.009 0.0359" rpy="0 0 0"/><geometry><sphere radius="0.05"/></geometry></collision>
  </link>
  <joint name="right_arm_elbow_yaw_joint" type="revolute">
    <parent link="right_arm_elbow_pitch_link"/><child link="right_arm_elbow_yaw_link"/><origin xyz="-0.0171 -0.018 0.09746" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/><limit lower="-1.8326" upper="1.8326" effort="100" velocity="1"/><dynamics damping="0.05" friction="0"/>
  </joint>
  <link name="right_arm_wrist_pitch_link">
    <inertial><origin xyz="-0.0131 0 0.0257"/><mass value="0.12"/><inertia ixx="0.000157" ixy="0" ixz="0" iyy="0.00017" iyz="0" izz="8.5e-05"/></inertial>
    <visual><origin xyz="-0.0131 0 0.0257" rpy="0 0 0"/><geometry><box size="0.07 0.06 0.11"/></geometry><material name="grey"/></visual>
    <collision><origin xyz="-0.0131 0 0.0257" rpy="0 0 0"/><geometry><box size="0.07 0.06 0.11"/></geometry></collision>
  </link>
  <joint name="right_arm_wrist_pitch_joint" type="revolute">
    <parent link="right_arm_elbow_yaw_link"/><child link="right_arm_wrist_pitch_link"/><origin xyz="0.02626 0.018 0.0718" rpy="0 0 0"/>
    <axis xyz="-1 0 0"/><limit lower="-1.8326" upper="1.8326" effort="100" velocity="1"/><dynamics damping="0.05" friction="0"/>
  </joint>
  <link name="right_arm_wrist_roll_link">
    <inertial><origin xyz="-0.00175 0.00485 0.02"/><mass value="0.1"/><inertia ixx="8.33333e-05" ixy="0" ixz="0" iyy="0.000106667" iyz="0" izz="8.33333e-05"/></inertial>
    <visual><origin xyz="-0.00175 0.00485 0.02" rpy="0 0 0"/><geometry><box size="0.08 0.06 0.08"/></geometry><material name="dark"/></visual>
    <collision><origin xyz="-0.00175 0.00485 0.02" rpy="0 0 0"/><geometry><box size="0.08 0.06 0.08"/></geometry></collision>
  </link>
  <joint name="right_arm_wrist_roll_joint" type="revolute">
    <parent link="right_arm_wrist_pitch_link"/><child link="right_arm_wrist_roll_link"/><origin xyz="-0.026255 0 0.051425" rpy="0 0 0"/>
    <axis xyz="0 0 1"/><limit lower="-2.618" upper="2.618" effort="100" velocity="1"/><dynamics damping="0.05" friction="0"/>
  </joint>
  <link name="right_arm_gripper_finger1_link">
    <inertial><origin xyz="-0.001 0 0"/><mass value="0.02"/><inertia ixx="2.26833e-06" ixy="0" ixz="0" iyy="1.76833e-06" iyz="0" izz="8.33333e-07"/></inertial>
    <visual><origin xyz="-0.001 0 0" rpy="0 0 0"/><geometry><box size="0.01 0.02 0.031"/></geometry><material name="orange"/></visual>
    <collision><origin xyz="-0.001 0 0" rpy="0 0 0"/><geometry><box size="0.01 0.02 0.031"/></geometry></collision>
    <contact><lateral_friction value="1.5"/></contact>
  </link>
  <joint name="right_arm_gripper_finger1_joint" type="prismatic">
    <parent link="right_arm_wrist_roll_link"/><child link="right_arm_gripper_finger1_link"/><origin xyz="-0.01331 0.00485 0.077225" rpy="0 0 0"/>
    <axis xyz="1 0 0"/><limit lower="-0.011" upper="0.0075" effort="20" velocity="0.05"/><dynamics damping="0.1" friction="0"/>
  </joint>
  <link name="right_arm_gripper_finger2_link">
    <inertial><origin xyz="0.001 0 0"/><mass value="0.02"/><inertia ixx="2.26833e-06" ixy="0" ixz="0" iyy="1.76833e-06" iyz="0" izz="8.33333e-07"/></inertial>
    <visual><origin xyz="0.001 0 0" rpy="0 0 0"/><geometry><box size="0.01 0.02 0.031"/></geometry><material name="orange"/></visual>
    <collision><origin xyz="0.001 0 0" rpy="0 0 0"/><geometry><box size="0.01 0.02 0.031"/></geometry></collision>
    <contact><lateral_friction value="1.5"/></contact>
  </link>
  <joint name="right_arm_gripper_finger2_joint" type="prismatic">
    <parent link="right_arm_wrist_roll_link"/><child link="right_arm_gripper_finger2_link"/><origin xyz="0.0098 0.00485 0.077225" rpy="0 0 0"/>
    <axis xyz="1 0 0"/><limit lower="-0.0075" upper="0.011" effort="20" velocity="0.05"/><dynamics damping="0.1" friction="0"/>
    <mimic joint="right_arm_gripper_finger1_joint" multiplier="-1" offset="0"/>
  </joint>
  <link name="right_arm_ee_link">
    <inertial><origin xyz="0 0 0"/><mass value="0.001"/><inertia ixx="1e-07" ixy="0" ixz="0" iyy="1e-07" iyz="0" izz="1e-07"/></inertial>
  </link>
  <joint name="right_arm_ee_joint" type="fixed">
    <parent link="right_arm_wrist_roll_link"/><child link="right_arm_ee_link"/><origin xyz="-0.002316 0.0079 0.079425" rpy="0 0 0"/>
  </joint>
  <!-- ================= left arm (right chain reflected in local x, see header) ================= -->
  <link name="left_arm_base_link">
    <inertial><origin xyz="0 0 0.0375"/><mass value="0.3"/><inertia ixx="0.000780625" ixy="0" ixz="0" iyy="0.000733525" iyz="0" izz="0.0012329"/></inertial>
    <visual><origin xyz="0 0 0.0375" rpy="0 0 0"/><geometry><box size="0.154 0.16 0.075"/></geometry><material name="white"/></visual>
    <collision><origin xyz="0 0 0.0375" rpy="0 0 0"/><geometry><box size="0.154 0.16 0.075"/></geometry></collision>
  </link>
  <joint name="left_arm_mount_joint" type="fixed">
    <parent link="base_link"/><child link="left_arm_base_link"/><origin xyz="0.067 0.162 0.8" rpy="-1.5707963267948966 1.5707963267948966 0"/>
  </joint>
  <link name="left_arm_shoulder_roll_link">
    <inertial><origin xyz="-0.01 0 0.06"/><mass value="0.2"/><inertia ixx="0.000237083" ixy="0" ixz="0" iyy="0.000147483" iyz="0" izz="0.000243733"/></inertial>
    <visual><origin xyz="-0.01 0 0.06" rpy="0 0 0"/><geometry><box size="0.068 0.1 0.065"/></geometry><material name="white"/></visual>
    <collision><origin xyz="-0.01 0 0.06" rpy="0 0 0"/><geometry><box size="0.068 0.1 0.065"/></geometry></collision>
  </link>
  <joint name="left_arm_shoulder_roll_joint" type="revolute">
    <parent link="left_arm_base_link"/><child link="left_arm_shoulder_roll_link"/><origin xyz="0 0 0.05315" rpy="0 0 0"/>
    <axis xyz="0 0 1"/><limit lower="-2.618" upper="2.618" effort="100" velocity="1"/><dynamics damping="0.05" friction="0"/>
  </joint>
  <link name="left_arm_shoulder_pitch_link">
    <inertial><origin xyz="0.011 -0.01 0.063"/><mass value="0.2"/><inertia ixx="0.000242" ixy="0" ixz="0" iyy="0.000242" iyz="0" izz="0.000242"/></inertial>
    <visual><origin xyz="0.011 -0.01 0.063" rpy="0 0 0"/><geometry><sphere radius="0.055"/></geometry><material name="grey"/></visual>
    <collision><origin xyz="0.011 -0.01 0.063" rpy="0 0 0"/><geometry><sphere radius="0.055"/></geometry></collision>
  </link>
  <joint name="left_arm_shoulder_pitch_joint" type="revolute">
    <parent link="left_arm_shoulder_roll_link"/><child link="left_arm_shoulder_pitch_link"/><origin xyz="-0.0205 0 0.12435" rpy="0 0 0"/>
    <axis xyz="1 0 0"/><limit lower="-1.8326" upper="1.8326" effort="100" velocity="1"/><dynamics damping="0.05" friction="0"/>
  </joint>
  <link name="left_arm_shoulder_yaw_link">
    <inertial><origin xyz="-0.009 0.0103 0.058"/><mass value="0.2"/><inertia ixx="0.000242" ixy="0" ixz="0" iyy="0.000242" iyz="0" izz="0.000242"/></inertial>
    <visual><origin xyz="-0.009 0.0103 0.058" rpy="0 0 0"/><geometry><sphere radius="0.055"/></geometry><material name="white"/></visual>
    <collision><origin xyz="-0.009 0.0103 0.058" rpy="0 0 0"/><geometry><sphere radius="0.055"/></geometry></collision>
  </link>
  <joint name="left_arm_shoulder_yaw_joint" type="revolute">
    <parent link="left_arm_shoulder_pitch_link"/><child link="left_arm_shoulder_yaw_link"/><origin xyz="0.0215 -0.0205 0.1255" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/><limit lower="-1.8326" upper="1.8326" effort="100" velocity="1"/><dynamics damping="0.05" friction="0"/>
  </joint>
  <link name="left_arm_elbow_pitch_link">
    <inertial><origin xyz="0.0086 -0.009 0.0487"/><mass value="0.18"/><inertia ixx="0.0002178" ixy="0" ixz="0" iyy="0.0002178" iyz="0" izz="0.0002178"/></inertial>
    <visual><origin xyz="0.0086 -0.009 0.0487" rpy="0 0 0"/><geometry><sphere radius="0.055"/></geometry><material name="grey"/></visual>
    <collision><origin xyz="0.0086 -0.009 0.0487" rpy="0 0 0"/><geometry><sphere radius="0.055"/></geometry></collision>
  </link>
  <joint name="left_arm_elbow_pitch_joint" type="revolute">
    <parent link="left_arm_shoulder_yaw_link"/><child link="left_arm_elbow_pitch_link"/><origin xyz="-0.018 0.0206 0.1158" rpy="0 0 0"/>
    <axis xyz="1 0 0"/><limit lower="-1.8326" upper="1.8326" effort="100" velocity="1"/><dynamics damping="0.05" friction="0"/>
  </joint>
  <link name="left_arm_elbow_yaw_link">
    <inertial><origin xyz="-0.0131 0.009 0.0359"/><mass value="0.15"/><inertia ixx="0.00015" ixy="0" ixz="0" iyy="0.00015" iyz="0" izz="0.00015"/></inertial>
    <visual><origin xyz="-0.0131 0.009 0.0359" rpy="0 0 0"/><geometry><sphere radius="0.05"/></geometry><material name="white"/></visual>
    <collision><origin xyz="-0.0131 0.009 0.0359" rpy="0 0 0"/><geometry><sphere radius="0.05"/></geometry></collision>
  </link>
  <joint name="left_arm_elbow_yaw_joint" type="revolute">
    <parent link="left_arm_elbow_pitch_link"/><child link="left_arm_elbow_yaw_link"/><origin xyz="0.0171 -0.018 0.09746" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/><limit lower="-1.8326" upper="1.8326" effort="100" velocity="1"/><dynamics damping="0.05" friction="0"/>
  </joint>
  <link name="left_arm_wrist_pitch_link">
    <inertial><origin xyz="0.0131 0 0.0257"/><mass value="0.12"/><inertia ixx="0.000157" ixy="0" ixz="0" iyy="0.00017" iyz="0" izz="8.5e-05"/></inertial>
    <visual><origin xyz="0.0131 0 0.0257" rpy="0 0 0"/><geometry><box size="0.07 0.06 0.11"/></geometry><material name="grey"/></visual>
    <collision><origin xyz="0.0131 0 0.0257" rpy="0 0 0"/><geometry><box size="0.07 0.06 0.11"/></geometry></collision>
  </link>
  <joint name="left_arm_wrist_pitch_joint" type="revolute">
    <parent link="left_arm_elbow_yaw_link"/><child link="left_arm_wrist_pitch_link"/><origin xyz="-0.02626 0.018 0.0718" rpy="0 0 0"/>
    <axis xyz="-1 0 0"/><limit lower="-1.8326" upper="1.8326" effort="100" velocity="1"/><dynamics damping="0.05" friction="0"/>
  </joint>
  <link name="left_arm_wrist_roll_link">
    <inertial><origin xyz="0.00175 0.00485 0.02"/><mass value="0.1"/><inertia ixx="8.33333e-05" ixy="0" ixz="0" iyy="0.000106667" iyz="0" izz="8.33333e-05"/></inertial>
    <visual><origin xyz="0.00175 0.00485 0.02" rpy="0 0 0"/><geometry><box size="0.08 0.06 0.08"/></geometry><material name="dark"/></visual>
    <collision><origin xyz="0.00175 0.00485 0.02" rpy="0 0 0"/><geometry><box size="0.08 0.06 0.08"/></geometry></collision>
  </link>
  <joint name="left_arm_wrist_roll_joint" type="revolute">
    <parent link="left_arm_wrist_pitch_link"/><child link="left_arm_wrist_roll_link"/><origin xyz="0.026255 0 0.051425" rpy="0 0 0"/>
    <axis xyz="0 0 1"/><limit lower="-2.618" upper="2.618" effort="100" velocity="1"/><dynamics damping="0.05" friction="0"/>
  </joint>
  <link name="left_arm_gripper_finger1_link">
    <inertial><origin xyz="0.001 0 0"/><mass value="0.02"/><inertia ixx="2.26833e-06" ixy="0" ixz="0" iyy="1.76833e-06" iyz="0" izz="8.33333e-07"/></inertial>
    <visual><origin xyz="0.001 0 0" rpy="0 0 0"/><geometry><box size="0.01 0.02 0.031"/></geometry><material name="orange"/></visual>
    <collision><origin xyz="0.001 0 0" rpy="0 0 0"/><geometry><box size="0.01 0.02 0.031"/></geometry></collision>
    <contact><lateral_friction value="1.5"/></contact>
  </link>
  <joint name="left_arm_gripper_finger1_joint" type="prismatic">
    <parent link="left_arm_wrist_roll_link"/><child link="left_arm_gripper_finger1_link"/><origin xyz="0.01331 0.00485 0.077225" rpy="0 0 0"/>
    <axis xyz="-1 0 0"/><limit lower="-0.011" upper="0.0075" effort="20" velocity="0.05"/><dynamics damping="0.1" friction="0"/>
  </joint>
  <link name="left_arm_gripper_finger2_link">
    <inertial><origin xyz="-0.001 0 0"/><mass value="0.02"/><inertia ixx="2.26833e-06" ixy="0" ixz="0" iyy="1.76833e-06" iyz="0" izz="8.33333e-07"/></inertial>
    <visual><origin xyz="-0.001 0 0" rpy="0 0 0"/><geometry><box size="0.01 0.02 0.031"/></geometry><material name="orange"/></visual>
    <collision><origin xyz="-0.001 0 0" rpy="0 0 0"/><geometry><box size="0.01 0.02 0.031"/></geometry></collision>
    <contact><lateral_friction value="1.5"/></contact>
  </link>
  <joint name="left_arm_gripper_finger2_joint" type="prismatic">
    <parent link="left_arm_wrist_roll_link"/><child link="left_arm_gripper_finger2_link"/><origin xyz="-0.0098 0.00485 0.077225" rpy="0 0 0"/>
    <axis xyz="-1 0 0"/><limit lower="-0.0075" upper="0.011" effort="20" velocity="0.05"/><dynamics damping="0.1" friction="0"/>
    <mimic joint="left_arm_gripper_finger1_joint" multiplier="-1" offset="0"/>
  </joint>
  <link name="left_arm_ee_link">
    <inertial><origin xyz="0 0 0"/><mass value="0.001"/><inertia ixx="1e-07" ixy="0" ixz="0" iyy="1e-07" iyz="0" izz="1e-07"/></inertial>
  </link>
  <joint name="left_arm_ee_joint" type="fixed">
    <parent link="left_arm_wrist_roll_link"/><child link="left_arm_ee_link"/><origin xyz="0.002316 0.0079 0.079425" rpy="0 0 0"/>
  </joint>
  <!-- pan-tilt unit: pan at (0.02,0,1.1075); tilt axis 0.08 above it (assumed); Xtion 0.1305 above the tilt axis so that at pan=tilt=0 xtion_link is at (0.016,-0.007,1.318) in base_link -->
  <link name="ptu_pan_link">
    <inertial><origin xyz="0 0 0.03"/><mass value="0.3"/><inertia ixx="0.0002125" ixy="0" ixz="0" iyy="0.0002125" iyz="0" izz="0.000245"/></inertial>
    <visual><origin xyz="0 0 0.03" rpy="0 0 0"/><geometry><box size="0.07 0.07 0.06"/></geometry><material name="dark"/></visual>
    <collision><origin xyz="0 0 0.03" rpy="0 0 0"/><geometry><box size="0.07 0.07 0.06"/></geometry></collision>
  </link>
  <joint name="ptu_pan_joint" type="revolute">
    <parent link="base_link"/><child link="ptu_pan_link"/><origin xyz="0.02 0 1.1075" rpy="0 0 0"/>
    <axis xyz="0 0 1"/><limit lower="-2.775" upper="2.775" effort="10" velocity="2"/><dynamics damping="0.05" friction="0"/>
  </joint>
  <link name="ptu_tilt_link">
    <inertial><origin xyz="0 0 0.05"/><mass value="0.15"/><inertia ixx="0.000205" ixy="0" ixz="0" iyy="0.00015625" iyz="0" izz="0.00011125"/></inertial>
    <visual><origin xyz="0 0 0.05" rpy="0 0 0"/><geometry><box size="0.05 0.08 0.1"/></geometry><material name="grey"/></visual>
    <collision><origin xyz="0 0 0.05" rpy="0 0 0"/><geometry><box size="0.05 0.08 0.1"/></geometry></collision>
  </link>
  <joint name="ptu_tilt_joint" type="revolute">
    <parent link="ptu_pan_link"/><child link="ptu_tilt_link"/><origin xyz="0 0 0.08" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/><limit lower="-1.396" upper="0.541" effort="10" velocity="2"/><dynamics damping="0.05" friction="0"/>
  </joint>
  <link name="xtion_link">
    <inertial><origin xyz="-0.01 0 0"/><mass value="0.2"/><inertia ixx="0.000555" ixy="0" ixz="0" iyy="4.16667e-05" iyz="0" izz="0.000566667"/></inertial>
    <visual><origin xyz="-0.02 0.007 0" rpy="0 0 0"/><geometry><box size="0.04 0.18 0.03"/></geometry><material name="black"/></visual>
  </link>
  <joint name="xtion_joint" type="fixed">
    <parent link="ptu_tilt_link"/><child link="xtion_link"/><origin xyz="-0.004 -0.007 0.1305" rpy="0 0 0"/>
  </joint>
  <link name="xtion_optical_frame">
    <inertial><origin xyz="0 0 0"/><mass value="0.001"/><inertia ixx="1e-07" ixy="0" ixz="0" iyy="1e-07" iyz="0" izz="1e-07"/></inertial>
  </link>
  <!-- ROS optical convention: z forward (= xtion_link x), x right (= -y), y down (= -z) -->
  <joint name="xtion_optical_joint" type="fixed">
    <parent link="xtion_link"/><child link="xtion_optical_frame"/><origin xyz="0 0 0" rpy="-1.5707963267948966 0 -1.5707963267948966"/>
  </joint>
  <link name="hokuyo_link">
    <inertial><origin xyz="0 0 0"/><mass value="0.16"/><inertia ixx="9.86667e-05" ixy="0" ixz="0" iyy="9.86667e-05" iyz="0" izz="6.66667e-05"/></inertial>
    <visual><origin xyz="0 0 -0.02" rpy="0 0 0"/><geometry><box size="0.05 0.05 0.07"/></geometry><material name="blue"/></visual>
  </link>
  <joint name="hokuyo_joint" type="fixed">
    <parent link="base_link"/><child link="hokuyo_link"/><origin xyz="0.1 0 0.3" rpy="0 0 0"/>
  </joint>
</robot>
