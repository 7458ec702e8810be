<?xml version="1.0"?>
<!-- The planar 4R arm of Lenarcic, "Effective secondary task execution of
     redundant manipulators", Fig. 2: four parallel revolute z-joints with link
     lengths 1.0, 0.9, 0.8 and 0.7 m, tip frame "ee". Each link is a 1 kg
     slender rod, so that gravity and inertia weighting are defined too.
     Limits of +-4 pi leave the joints free in every configuration the paper prints. -->
<robot name="planar_4r">
  <material name="base_grey"><color rgba="0.35 0.35 0.38 1"/></material>
  <material name="joint_black"><color rgba="0.10 0.10 0.12 1"/></material>
  <material name="link1_color"><color rgba="0.20 0.45 0.80 1"/></material>
  <material name="link2_color"><color rgba="0.15 0.60 0.45 1"/></material>
  <material name="link3_color"><color rgba="0.85 0.55 0.15 1"/></material>
  <material name="link4_color"><color rgba="0.75 0.25 0.30 1"/></material>
  <link name="base_link">
    <visual><origin xyz="0 0 -0.06"/><geometry><cylinder radius="0.12" length="0.08"/></geometry><material name="base_grey"/></visual>
  </link>
  <link name="link1">
    <inertial><origin xyz="0.5 0 0"/><mass value="1.0"/><inertia ixx="1e-4" ixy="0" ixz="0" iyy="0.0833333" iyz="0" izz="0.0833333"/></inertial>
    <visual><origin xyz="0.5 0 0"/><geometry><box size="1 0.05 0.03"/></geometry><material name="link1_color"/></visual>
    <visual><geometry><cylinder radius="0.045" length="0.07"/></geometry><material name="joint_black"/></visual>
  </link>
  <link name="link2">
    <inertial><origin xyz="0.45 0 0"/><mass value="1.0"/><inertia ixx="1e-4" ixy="0" ixz="0" iyy="0.0675" iyz="0" izz="0.0675"/></inertial>
    <visual><origin xyz="0.45 0 0"/><geometry><box size="0.9 0.05 0.03"/></geometry><material name="link2_color"/></visual>
    <visual><geometry><cylinder radius="0.045" length="0.07"/></geometry><material name="joint_black"/></visual>
  </link>
  <link name="link3">
    <inertial><origin xyz="0.4 0 0"/><mass value="1.0"/><inertia ixx="1e-4" ixy="0" ixz="0" iyy="0.0533333" iyz="0" izz="0.0533333"/></inertial>
    <visual><origin xyz="0.4 0 0"/><geometry><box size="0.8 0.05 0.03"/></geometry><material name="link3_color"/></visual>
    <visual><geometry><cylinder radius="0.045" length="0.07"/></geometry><material name="joint_black"/></visual>
  </link>
  <link name="link4">
    <inertial><origin xyz="0.35 0 0"/><mass value="1.0"/><inertia ixx="1e-4" ixy="0" ixz="0" iyy="0.0408333" iyz="0" izz="0.0408333"/></inertial>
    <visual><origin xyz="0.35 0 0"/><geometry><box size="0.7 0.05 0.03"/></geometry><material name="link4_color"/></visual>
    <visual><geometry><cylinder radius="0.045" length="0.07"/></geometry><material name="joint_black"/></visual>
  </link>
  <link name="ee">
    <visual><geometry><sphere radius="0.035"/></geometry><material name="joint_black"/></visual>
  </link>
  <joint name="joint1" type="revolute">
    <parent link="base_link"/><child link="link1"/>
    <origin xyz="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-12.566370614359172" upper="12.566370614359172" effort="100" velocity="10"/>
  </joint>
  <joint name="joint2" type="revolute">
    <parent link="link1"/><child link="link2"/>
    <origin xyz="1 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-12.566370614359172" upper="12.566370614359172" effort="100" velocity="10"/>
  </joint>
  <joint name="joint3" type="revolute">
    <parent link="link2"/><child link="link3"/>
    <origin xyz="0.9 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-12.566370614359172" upper="12.566370614359172" effort="100" velocity="10"/>
  </joint>
  <joint name="joint4" type="revolute">
    <parent link="link3"/><child link="link4"/>
    <origin xyz="0.8 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-12.566370614359172" upper="12.566370614359172" effort="100" velocity="10"/>
  </joint>
  <joint name="ee_joint" type="fixed">
    <parent link="link4"/><child link="ee"/><origin xyz="0.7 0 0"/>
  </joint>
</robot>
