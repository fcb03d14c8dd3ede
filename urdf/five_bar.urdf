<?xml version="1.0"?>
<robot name="five_bar">
  <material name="grey"><color rgba="0.5 0.5 0.55 1"/></material>
  <material name="blue"><color rgba="0.2 0.4 0.8 1"/></material>
  <material name="orange"><color rgba="0.9 0.5 0.1 1"/></material>
  <link name="base">
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><box size="0.2 0.02 0.02"/></geometry><material name="grey"/></visual>
  </link>
  <link name="left_proximal">
    <inertial><origin xyz="0.125 0.0 0.0" rpy="0 0 0"/><mass value="0.1"/><inertia ixx="5.208333333333333e-05" ixy="0" ixz="0" iyy="0.0005208333333333333" iyz="0" izz="0.0005208333333333333"/></inertial>
    <visual><origin xyz="0.125 0.0 0.0" rpy="0 0 0"/><geometry><box size="0.25 0.02 0.01"/></geometry><material name="blue"/></visual>
  </link>
  <link name="left_distal">
    <inertial><origin xyz="0.125 0.0 0.0" rpy="0 0 0"/><mass value="0.1"/><inertia ixx="5.208333333333333e-05" ixy="0" ixz="0" iyy="0.0005208333333333333" iyz="0" izz="0.0005208333333333333"/></inertial>
    <visual><origin xyz="0.125 0.0 0.0" rpy="0 0 0"/><geometry><box size="0.25 0.02 0.01"/></geometry><material name="orange"/></visual>
  </link>
  <joint name="left_actuator" type="revolute">
    <parent link="base"/><child link="left_proximal"/>
    <origin xyz="-0.1 0.0 0.0" rpy="0.0 0.0 2.135122896190868"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="2.0" velocity="50"/>
    <dynamics damping="0.001" friction="0.01"/>
  </joint>
  <joint name="left_elbow" type="revolute">
    <parent link="left_proximal"/><child link="left_distal"/>
    <origin xyz="0.25 0.0 0.0" rpy="0.0 0.0 -1.7721542475852274"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="0.0" velocity="50"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
  <link name="right_proximal">
    <inertial><origin xyz="0.125 0.0 0.0" rpy="0 0 0"/><mass value="0.1"/><inertia ixx="5.208333333333333e-05" ixy="0" ixz="0" iyy="0.0005208333333333333" iyz="0" izz="0.0005208333333333333"/></inertial>
    <visual><origin xyz="0.125 0.0 0.0" rpy="0 0 0"/><geometry><box size="0.25 0.02 0.01"/></geometry><material name="blue"/></visual>
  </link>
  <link name="right_distal">
    <inertial><origin xyz="0.125 0.0 0.0" rpy="0 0 0"/><mass value="0.1"/><inertia ixx="5.208333333333333e-05" ixy="0" ixz="0" iyy="0.0005208333333333333" iyz="0" izz="0.0005208333333333333"/></inertial>
    <visual><origin xyz="0.125 0.0 0.0" rpy="0 0 0"/><geometry><box size="0.25 0.02 0.01"/></geometry><material name="orange"/></visual>
  </link>
  <joint name="right_actuator" type="revolute">
    <parent link="base"/><child link="right_proximal"/>
    <origin xyz="0.1 0.0 0.0" rpy="0.0 0.0 1.0064697573989252"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="2.0" velocity="50"/>
    <dynamics damping="0.001" friction="0.01"/>
  </joint>
  <joint name="right_elbow" type="revolute">
    <parent link="right_proximal"/><child link="right_distal"/>
    <origin xyz="0.25 0.0 0.0" rpy="0.0 0.0 1.7721542475852272"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="0.0" velocity="50"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
  <link name="tool">
  </link>
  <joint name="tool_mount" type="fixed">
    <parent link="left_distal"/><child link="tool"/>
    <origin xyz="0.25 0.0 0.0" rpy="0.0 0.0 0.0"/>
  </joint>
  <loop_joint name="distal_joint" type="revolute">
    <link1 link="right_distal" xyz="0.25 0.0 0.0" rpy="0 0 0"/>
    <link2 link="left_distal" xyz="0.25 0.0 0.0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
  </loop_joint>
  <transmission name="left_actuator_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="left_actuator"><hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface></joint>
    <actuator name="left_actuator_motor"><mechanicalReduction>1</mechanicalReduction></actuator>
  </transmission>
  <transmission name="right_actuator_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="right_actuator"><hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface></joint>
    <actuator name="right_actuator_motor"><mechanicalReduction>1</mechanicalReduction></actuator>
  </transmission>
  <task link="tool" coordinates="x y" home="0.0 0.3"/>
</robot>
