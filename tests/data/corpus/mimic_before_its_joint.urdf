<?xml version="1.0"?>
<robot name="fuzz">
<link name="base"></link>
<link name="l1"><inertial><origin xyz="0.2 0 0"/><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.02"/></inertial><visual><geometry><box size="0.4 0.05 0.05"/></geometry></visual></link>
<link name="tip"></link>
<link name="f1"><inertial><origin xyz="0.2 0 0"/><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.02"/></inertial><visual><geometry><box size="0.4 0.05 0.05"/></geometry></visual></link>
<link name="f2"><inertial><origin xyz="0.2 0 0"/><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.02"/></inertial><visual><geometry><box size="0.4 0.05 0.05"/></geometry></visual></link>
<joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><origin xyz="0 0 0.1" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-2" upper="2" effort="10" velocity="2"/></joint>
<joint name="tip_joint" type="fixed"><parent link="l1"/><child link="tip"/><origin xyz="0.4 0 0" rpy="0 0 0"/></joint>
<joint name="finger1" type="prismatic"><parent link="l1"/><child link="f1"/><origin xyz="0.5 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="0" upper="0.04" effort="10" velocity="2"/><mimic joint="finger2" multiplier="1" offset="0"/></joint>
<joint name="finger2" type="prismatic"><parent link="l1"/><child link="f2"/><origin xyz="0.5 0 0" rpy="0 0 0"/><axis xyz="0 -1 0"/><limit lower="0" upper="0.04" effort="10" velocity="2"/></joint>
</robot>
