<?xml version="1.0"?>
<robot name="planar_4rrr">
  <material name="grey"><color rgba="0.5 0.5 0.55 1"/></material>
  <material name="blue"><color rgba="0.2 0.4 0.8 1"/></material>
  <material name="orange"><color rgba="0.9 0.5 0.1 1"/></material>
  <link name="base">
    <visual><origin xyz="-0.3 0.1 0.0" rpy="0 0 0"/><geometry><cylinder radius="0.02" length="0.02"/></geometry><material name="grey"/></visual>
    <visual><origin xyz="0.3 0.1 0.0" rpy="0 0 0"/><geometry><cylinder radius="0.02" length="0.02"/></geometry><material name="grey"/></visual>
    <visual><origin xyz="0.3 0.7 0.0" rpy="0 0 0"/><geometry><cylinder radius="0.02" length="0.02"/></geometry><material name="grey"/></visual>
    <visual><origin xyz="-0.3 0.7 0.0" rpy="0 0 0"/><geometry><cylinder radius="0.02" length="0.02"/></geometry><material name="grey"/></visual>
  </link>
  <link name="leg1_proximal">
    <inertial><origin xyz="0.15 0.0 0.0" rpy="0 0 0"/><mass value="0.4"/><inertia ixx="0.00030000000000000003" ixy="0" ixz="0" iyy="0.003" iyz="0" izz="0.003"/></inertial>
    <visual><origin xyz="0.15 0.0 0.0" rpy="0 0 0"/><geometry><box size="0.3 0.02 0.01"/></geometry><material name="blue"/></visual>
  </link>
  <link name="leg1_distal">
    <inertial><origin xyz="0.15 0.0 0.0" rpy="0 0 0"/><mass value="0.3"/><inertia ixx="0.000225" ixy="0" ixz="0" iyy="0.00225" iyz="0" izz="0.00225"/></inertial>
    <visual><origin xyz="0.15 0.0 0.0" rpy="0 0 0"/><geometry><box size="0.3 0.02 0.01"/></geometry><material name="orange"/></visual>
  </link>
  <joint name="leg1_actuator" type="revolute">
    <parent link="base"/><child link="leg1_proximal"/>
    <origin xyz="-0.3 0.1 0.0" rpy="0.0 0.0 1.7037799939090483"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="10.0" velocity="50"/>
    <dynamics damping="0.01" friction="0.05"/>
  </joint>
  <joint name="leg1_elbow" type="revolute">
    <parent link="leg1_proximal"/><child link="leg1_distal"/>
    <origin xyz="0.3 0.0 0.0" rpy="0.0 0.0 -1.8367636610232"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="0.0" velocity="50"/>
    <dynamics damping="0.0" friction="0.005"/>
  </joint>
  <link name="leg1_platform_pivot">
  </link>
  <joint name="leg1_platform" type="revolute">
    <parent link="leg1_distal"/><child link="leg1_platform_pivot"/>
    <origin xyz="0.3 0.0 0.0" rpy="0.0 0.0 1.7037799939090483"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="0.0" velocity="50"/>
    <dynamics damping="0.0" friction="0.005"/>
  </joint>
  <link name="platform">
    <inertial><origin xyz="0.0 0.0 0.0" rpy="0 0 0"/><mass value="0.5"/><inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><cylinder radius="0.06" length="0.01"/></geometry><material name="grey"/></visual>
  </link>
  <joint name="platform_mount" type="fixed">
    <parent link="leg1_platform_pivot"/><child link="platform"/>
    <origin xyz="0.04242640687119285 -0.042426406871192854 0.0" rpy="0.0 0.0 0.0"/>
  </joint>
  <link name="leg2_proximal">
    <inertial><origin xyz="0.15 0.0 0.0" rpy="0 0 0"/><mass value="0.4"/><inertia ixx="0.00030000000000000003" ixy="0" ixz="0" iyy="0.003" iyz="0" izz="0.003"/></inertial>
    <visual><origin xyz="0.15 0.0 0.0" rpy="0 0 0"/><geometry><box size="0.3 0.02 0.01"/></geometry><material name="blue"/></visual>
  </link>
  <link name="leg2_distal">
    <inertial><origin xyz="0.15 0.0 0.0" rpy="0 0 0"/><mass value="0.3"/><inertia ixx="0.000225" ixy="0" ixz="0" iyy="0.00225" iyz="0" izz="0.00225"/></inertial>
    <visual><origin xyz="0.15 0.0 0.0" rpy="0 0 0"/><geometry><box size="0.3 0.02 0.01"/></geometry><material name="orange"/></visual>
  </link>
  <joint name="leg2_actuator" type="revolute">
    <parent link="base"/><child link="leg2_proximal"/>
    <origin xyz="0.3 0.1 0.0" rpy="0.0 0.0 -3.008608986475642"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="10.0" velocity="50"/>
    <dynamics damping="0.01" friction="0.05"/>
  </joint>
  <joint name="leg2_elbow" type="revolute">
    <parent link="leg2_proximal"/><child link="leg2_distal"/>
    <origin xyz="0.3 0.0 0.0" rpy="0.0 0.0 4.446421646156386"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="0.0" velocity="50"/>
    <dynamics damping="0.0" friction="0.005"/>
  </joint>
  <link name="leg3_proximal">
    <inertial><origin xyz="0.15 0.0 0.0" rpy="0 0 0"/><mass value="0.4"/><inertia ixx="0.00030000000000000003" ixy="0" ixz="0" iyy="0.003" iyz="0" izz="0.003"/></inertial>
    <visual><origin xyz="0.15 0.0 0.0" rpy="0 0 0"/><geometry><box size="0.3 0.02 0.01"/></geometry><material name="blue"/></visual>
  </link>
  <link name="leg3_distal">
    <inertial><origin xyz="0.15 0.0 0.0" rpy="0 0 0"/><mass value="0.3"/><inertia ixx="0.000225" ixy="0" ixz="0" iyy="0.00225" iyz="0" izz="0.00225"/></inertial>
    <visual><origin xyz="0.15 0.0 0.0" rpy="0 0 0"/><geometry><box size="0.3 0.02 0.01"/></geometry><material name="orange"/></visual>
  </link>
  <joint name="leg3_actuator" type="revolute">
    <parent link="base"/><child link="leg3_proximal"/>
    <origin xyz="0.3 0.7 0.0" rpy="0.0 0.0 -1.4378126596807448"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="10.0" velocity="50"/>
    <dynamics damping="0.01" friction="0.05"/>
  </joint>
  <joint name="leg3_elbow" type="revolute">
    <parent link="leg3_proximal"/><child link="leg3_distal"/>
    <origin xyz="0.3 0.0 0.0" rpy="0.0 0.0 4.446421646156386"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="0.0" velocity="50"/>
    <dynamics damping="0.0" friction="0.005"/>
  </joint>
  <link name="leg4_proximal">
    <inertial><origin xyz="0.15 0.0 0.0" rpy="0 0 0"/><mass value="0.4"/><inertia ixx="0.00030000000000000003" ixy="0" ixz="0" iyy="0.003" iyz="0" izz="0.003"/></inertial>
    <visual><origin xyz="0.15 0.0 0.0" rpy="0 0 0"/><geometry><box size="0.3 0.02 0.01"/></geometry><material name="blue"/></visual>
  </link>
  <link name="leg4_distal">
    <inertial><origin xyz="0.15 0.0 0.0" rpy="0 0 0"/><mass value="0.3"/><inertia ixx="0.000225" ixy="0" ixz="0" iyy="0.00225" iyz="0" izz="0.00225"/></inertial>
    <visual><origin xyz="0.15 0.0 0.0" rpy="0 0 0"/><geometry><box size="0.3 0.02 0.01"/></geometry><material name="orange"/></visual>
  </link>
  <joint name="leg4_actuator" type="revolute">
    <parent link="base"/><child link="leg4_proximal"/>
    <origin xyz="-0.3 0.7 0.0" rpy="0.0 0.0 0.13298366711415158"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="10.0" velocity="50"/>
    <dynamics damping="0.01" friction="0.05"/>
  </joint>
  <joint name="leg4_elbow" type="revolute">
    <parent link="leg4_proximal"/><child link="leg4_distal"/>
    <origin xyz="0.3 0.0 0.0" rpy="0.0 0.0 -1.8367636610231999"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="0.0" velocity="50"/>
    <dynamics damping="0.0" friction="0.005"/>
  </joint>
  <loop_joint name="leg2_platform" type="revolute">
    <link1 link="leg2_distal" xyz="0.3 0.0 0.0" rpy="0 0 0"/>
    <link2 link="platform" xyz="-0.04242640687119286 -0.04242640687119285 0.0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <dynamics damping="0" friction="0.005"/>
  </loop_joint>
  <loop_joint name="leg3_platform" type="revolute">
    <link1 link="leg3_distal" xyz="0.3 0.0 0.0" rpy="0 0 0"/>
    <link2 link="platform" xyz="0.04242640687119284 -0.04242640687119286 0.0" rpy="0.01 0 0"/>
    <axis xyz="0 0 1"/>
    <dynamics damping="0" friction="0.005"/>
  </loop_joint>
  <loop_joint name="leg4_platform" type="revolute">
    <link1 link="leg4_distal" xyz="0.3 0.0 0.0" rpy="0 0 0"/>
    <link2 link="platform" xyz="0.042426406871192854 0.04242640687119285 0.0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <dynamics damping="0" friction="0.005"/>
  </loop_joint>
  <transmission name="leg1_actuator_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="leg1_actuator"><hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface></joint>
    <actuator name="leg1_actuator_motor"><mechanicalReduction>1</mechanicalReduction></actuator>
  </transmission>
  <transmission name="leg2_actuator_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="leg2_actuator"><hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface></joint>
    <actuator name="leg2_actuator_motor"><mechanicalReduction>1</mechanicalReduction></actuator>
  </transmission>
  <transmission name="leg3_actuator_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="leg3_actuator"><hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface></joint>
    <actuator name="leg3_actuator_motor"><mechanicalReduction>1</mechanicalReduction></actuator>
  </transmission>
  <transmission name="leg4_actuator_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="leg4_actuator"><hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface></joint>
    <actuator name="leg4_actuator_motor"><mechanicalReduction>1</mechanicalReduction></actuator>
  </transmission>
  <task link="platform" coordinates="x y yaw" home="0.0 0.4 1.5707963267948966"/>
</robot>
