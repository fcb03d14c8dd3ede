<?xml version="1.0"?>
<robot name="ankle_redundant">
  <material name="grey"><color rgba="0.5 0.5 0.55 1"/></material>
  <material name="blue"><color rgba="0.2 0.4 0.8 1"/></material>
  <material name="orange"><color rgba="0.9 0.5 0.1 1"/></material>
  <link name="shank">
    <visual><origin xyz="0 0 0.16999999999999998" rpy="0 0 0"/><geometry><cylinder radius="0.025" length="0.33999999999999997"/></geometry><material name="grey"/></visual>
  </link>
  <link name="ankle_cross">
    <inertial><origin xyz="0.0 0.0 0.0" rpy="0 0 0"/><mass value="0.05"/><inertia ixx="1e-05" ixy="0" ixz="0" iyy="1e-05" iyz="0" izz="1e-05"/></inertial>
  </link>
  <link name="foot">
    <inertial><origin xyz="0.04 0.0 -0.05" rpy="0 0 0"/><mass value="1.0"/><inertia ixx="0.0011333333333333334" ixy="0" ixz="0" iyy="0.004333333333333333" iyz="0" izz="0.004866666666666667"/></inertial>
    <visual><origin xyz="0.04 0.0 -0.05" rpy="0 0 0"/><geometry><box size="0.22 0.1 0.06"/></geometry><material name="grey"/></visual>
  </link>
  <link name="left_crank">
    <inertial><origin xyz="-0.03 0.0 0.0" rpy="0 0 0"/><mass value="0.12"/><inertia ixx="1e-05" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.002"/></inertial>
    <visual><origin xyz="-0.03 0.0 0.0" rpy="0 0 0"/><geometry><box size="0.06 0.015 0.015"/></geometry><material name="blue"/></visual>
  </link>
  <link name="left_rod_cross">
    <inertial><origin xyz="0.0 0.0 0.0" rpy="0 0 0"/><mass value="0.01"/><inertia ixx="1e-06" ixy="0" ixz="0" iyy="1e-06" iyz="0" izz="1e-06"/></inertial>
  </link>
  <link name="left_rod">
    <inertial><origin xyz="0.0 0.0 -0.15" rpy="0 0 0"/><mass value="0.06"/><inertia ixx="0.00044999999999999993" ixy="0" ixz="0" iyy="0.00044999999999999993" iyz="0" izz="1e-06"/></inertial>
    <visual><origin xyz="0.0 0.0 -0.15" rpy="0 0 0"/><geometry><cylinder radius="0.005" length="0.3"/></geometry><material name="orange"/></visual>
  </link>
  <link name="right_crank">
    <inertial><origin xyz="-0.03 0.0 0.0" rpy="0 0 0"/><mass value="0.12"/><inertia ixx="1e-05" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.002"/></inertial>
    <visual><origin xyz="-0.03 0.0 0.0" rpy="0 0 0"/><geometry><box size="0.06 0.015 0.015"/></geometry><material name="blue"/></visual>
  </link>
  <link name="right_rod_cross">
    <inertial><origin xyz="0.0 0.0 0.0" rpy="0 0 0"/><mass value="0.01"/><inertia ixx="1e-06" ixy="0" ixz="0" iyy="1e-06" iyz="0" izz="1e-06"/></inertial>
  </link>
  <link name="right_rod">
    <inertial><origin xyz="0.0 0.0 -0.15" rpy="0 0 0"/><mass value="0.06"/><inertia ixx="0.00044999999999999993" ixy="0" ixz="0" iyy="0.00044999999999999993" iyz="0" izz="1e-06"/></inertial>
    <visual><origin xyz="0.0 0.0 -0.15" rpy="0 0 0"/><geometry><cylinder radius="0.005" length="0.3"/></geometry><material name="orange"/></visual>
  </link>
  <link name="front_crank">
    <inertial><origin xyz="0.03 0.0 0.0" rpy="0 0 0"/><mass value="0.12"/><inertia ixx="1e-05" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.002"/></inertial>
    <visual><origin xyz="0.03 0.0 0.0" rpy="0 0 0"/><geometry><box size="0.06 0.015 0.015"/></geometry><material name="blue"/></visual>
  </link>
  <link name="front_rod_cross">
    <inertial><origin xyz="0.0 0.0 0.0" rpy="0 0 0"/><mass value="0.01"/><inertia ixx="1e-06" ixy="0" ixz="0" iyy="1e-06" iyz="0" izz="1e-06"/></inertial>
  </link>
  <link name="front_rod">
    <inertial><origin xyz="0.0 0.0 -0.15" rpy="0 0 0"/><mass value="0.06"/><inertia ixx="0.00044999999999999993" ixy="0" ixz="0" iyy="0.00044999999999999993" iyz="0" izz="1e-06"/></inertial>
    <visual><origin xyz="0.0 0.0 -0.15" rpy="0 0 0"/><geometry><cylinder radius="0.005" length="0.3"/></geometry><material name="orange"/></visual>
  </link>
  <joint name="ankle_pitch" type="revolute">
    <parent link="shank"/><child link="ankle_cross"/>
    <origin xyz="0.0 0.0 0.0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="0.0" velocity="30"/>
    <dynamics damping="0.0" friction="0.002"/>
  </joint>
  <joint name="ankle_roll" type="revolute">
    <parent link="ankle_cross"/><child link="foot"/>
    <origin xyz="0.0 0.0 0.0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="0.0" velocity="30"/>
    <dynamics damping="0.0" friction="0.002"/>
  </joint>
  <joint name="left_crank" type="revolute">
    <parent link="shank"/><child link="left_crank"/>
    <origin xyz="0.0 0.05 0.27999999999999997" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="40.0" velocity="30"/>
    <dynamics damping="0.01" friction="0.05"/>
  </joint>
  <joint name="left_rod_pitch" type="revolute">
    <parent link="left_crank"/><child link="left_rod_cross"/>
    <origin xyz="-0.06 0.0 0.0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="0.0" velocity="30"/>
    <dynamics damping="0.0" friction="0.002"/>
  </joint>
  <joint name="left_rod_roll" type="revolute">
    <parent link="left_rod_cross"/><child link="left_rod"/>
    <origin xyz="0.0 0.0 0.0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="0.0" velocity="30"/>
    <dynamics damping="0.0" friction="0.002"/>
  </joint>
  <joint name="right_crank" type="revolute">
    <parent link="shank"/><child link="right_crank"/>
    <origin xyz="0.0 -0.05 0.27999999999999997" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="40.0" velocity="30"/>
    <dynamics damping="0.01" friction="0.05"/>
  </joint>
  <joint name="right_rod_pitch" type="revolute">
    <parent link="right_crank"/><child link="right_rod_cross"/>
    <origin xyz="-0.06 0.0 0.0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="0.0" velocity="30"/>
    <dynamics damping="0.0" friction="0.002"/>
  </joint>
  <joint name="right_rod_roll" type="revolute">
    <parent link="right_rod_cross"/><child link="right_rod"/>
    <origin xyz="0.0 0.0 0.0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="0.0" velocity="30"/>
    <dynamics damping="0.0" friction="0.002"/>
  </joint>
  <joint name="front_crank" type="revolute">
    <parent link="shank"/><child link="front_crank"/>
    <origin xyz="0.0 0.0 0.27999999999999997" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="40.0" velocity="30"/>
    <dynamics damping="0.01" friction="0.05"/>
  </joint>
  <joint name="front_rod_pitch" type="revolute">
    <parent link="front_crank"/><child link="front_rod_cross"/>
    <origin xyz="0.06 0.0 0.0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="0.0" velocity="30"/>
    <dynamics damping="0.0" friction="0.002"/>
  </joint>
  <joint name="front_rod_roll" type="revolute">
    <parent link="front_rod_cross"/><child link="front_rod"/>
    <origin xyz="0.0 0.0 0.0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="0.0" velocity="30"/>
    <dynamics damping="0.0" friction="0.002"/>
  </joint>
  <loop_joint name="left_rod_foot" type="spherical">
    <link1 link="left_rod" xyz="0.0 0.0 -0.3" rpy="0 0 0"/>
    <link2 link="foot" xyz="-0.06 0.05 -0.02" rpy="0 0 0"/>
  </loop_joint>
  <loop_joint name="right_rod_foot" type="spherical">
    <link1 link="right_rod" xyz="0.0 0.0 -0.3" rpy="0 0 0"/>
    <link2 link="foot" xyz="-0.06 -0.05 -0.02" rpy="0 0 0"/>
  </loop_joint>
  <loop_joint name="front_rod_foot" type="spherical">
    <link1 link="front_rod" xyz="0.0 0.0 -0.3" rpy="0 0 0"/>
    <link2 link="foot" xyz="0.06 0.0 -0.02" rpy="0 0 0"/>
  </loop_joint>
  <transmission name="left_crank_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="left_crank"><hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface></joint>
    <actuator name="left_crank_motor"><mechanicalReduction>1</mechanicalReduction></actuator>
  </transmission>
  <transmission name="right_crank_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="right_crank"><hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface></joint>
    <actuator name="right_crank_motor"><mechanicalReduction>1</mechanicalReduction></actuator>
  </transmission>
  <transmission name="front_crank_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="front_crank"><hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface></joint>
    <actuator name="front_crank_motor"><mechanicalReduction>1</mechanicalReduction></actuator>
  </transmission>
  <task link="foot" coordinates="roll pitch" home="0 0"/>
</robot>
