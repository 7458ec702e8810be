<?xml version="1.0"?>
<robot name="fuzz">
<link name="base"></link>
<link name="l1"><inertial><origin xyz="0.2 0 0"/><mass value="1"/><inertia ixx="1" ixy="2" ixz="0" iyy="1" iyz="0" izz="1"/></inertial><visual><geometry><box size="0.4 0.05 0.05"/></geometry></visual></link>
<link name="l2"><inertial><origin xyz="0.2 0 0"/><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.02"/></inertial><visual><geometry><box size="0.4 0.05 0.05"/></geometry></visual></link>
<link name="l3"><inertial><origin xyz="0.2 0 0"/><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.02"/></inertial><visual><geometry><box size="0.4 0.05 0.05"/></geometry></visual></link>
<link name="tip"></link>
<joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><origin xyz="0 0 0.1" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-2" upper="2" effort="10" velocity="2"/></joint>
<joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/><origin xyz="0.5 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-2" upper="2" effort="10" velocity="2"/></joint>
<joint name="j3" type="revolute"><parent link="l2"/><child link="l3"/><origin xyz="0.5 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-2" upper="2" effort="10" velocity="2"/></joint>
<joint name="tip_joint" type="fixed"><parent link="l3"/><child link="tip"/><origin xyz="0.4 0 0" rpy="0 0 0"/></joint>
</robot>
