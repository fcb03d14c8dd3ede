<?xml version="1.0"?>
<robot name="delta_redundant">
  <material name="grey"><color rgba="0.5 0.5 0.55 1"/></material>
  <material name="blue"><color rgba="0.2 0.4 0.8 1"/></material>
  <material name="orange"><color rgba="0.9 0.5 0.1 1"/></material>
  <link name="base">
    <visual><origin xyz="0 0 0.01" rpy="0 0 0"/><geometry><cylinder radius="0.23" length="0.02"/></geometry><material name="grey"/></visual>
  </link>
  <link name="leg1_arm">
    <inertial><origin xyz="0.1 0.0 0.0" rpy="0 0 0"/><mass value="0.25"/><inertia ixx="1e-05" ixy="0" ixz="0" iyy="0.0008333333333333335" iyz="0" izz="0.0008333333333333335"/></inertial>
    <visual><origin xyz="0.1 0.0 0.0" rpy="0 0 0"/><geometry><box size="0.2 0.02 0.02"/></geometry><material name="blue"/></visual>
  </link>
  <link name="leg1_elbow_cross">
    <inertial><origin xyz="0.0 0.0 0.0" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="2e-06" ixy="0" ixz="0" iyy="2e-06" iyz="0" izz="2e-06"/></inertial>
  </link>
  <link name="leg1_forearm">
    <inertial><origin xyz="0.25 0.0 0.0" rpy="0 0 0"/><mass value="0.1"/><inertia ixx="6.250000000000001e-05" ixy="0" ixz="0" iyy="0.0020833333333333333" iyz="0" izz="0.0021458333333333334"/></inertial>
    <visual><origin xyz="0.25 0.0 0.0" rpy="0 0 0"/><geometry><box size="0.5 0.05 0.01"/></geometry><material name="orange"/></visual>
  </link>
  <link name="leg1_platform_cross">
    <inertial><origin xyz="0.0 0.0 0.0" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="2e-06" ixy="0" ixz="0" iyy="2e-06" iyz="0" izz="2e-06"/></inertial>
  </link>
  <link name="leg2_arm">
    <inertial><origin xyz="0.1 0.0 0.0" rpy="0 0 0"/><mass value="0.25"/><inertia ixx="1e-05" ixy="0" ixz="0" iyy="0.0008333333333333335" iyz="0" izz="0.0008333333333333335"/></inertial>
    <visual><origin xyz="0.1 0.0 0.0" rpy="0 0 0"/><geometry><box size="0.2 0.02 0.02"/></geometry><material name="blue"/></visual>
  </link>
  <link name="leg2_elbow_cross">
    <inertial><origin xyz="0.0 0.0 0.0" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="2e-06" ixy="0" ixz="0" iyy="2e-06" iyz="0" izz="2e-06"/></inertial>
  </link>
  <link name="leg2_forearm">
    <inertial><origin xyz="0.25 0.0 0.0" rpy="0 0 0"/><mass value="0.1"/><inertia ixx="6.250000000000001e-05" ixy="0" ixz="0" iyy="0.0020833333333333333" iyz="0" izz="0.0021458333333333334"/></inertial>
    <visual><origin xyz="0.25 0.0 0.0" rpy="0 0 0"/><geometry><box size="0.5 0.05 0.01"/></geometry><material name="orange"/></visual>
  </link>
  <link name="leg2_platform_cross">
    <inertial><origin xyz="0.0 0.0 0.0" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="2e-06" ixy="0" ixz="0" iyy="2e-06" iyz="0" izz="2e-06"/></inertial>
  </link>
  <link name="leg3_arm">
    <inertial><origin xyz="0.1 0.0 0.0" rpy="0 0 0"/><mass value="0.25"/><inertia ixx="1e-05" ixy="0" ixz="0" iyy="0.0008333333333333335" iyz="0" izz="0.0008333333333333335"/></inertial>
    <visual><origin xyz="0.1 0.0 0.0" rpy="0 0 0"/><geometry><box size="0.2 0.02 0.02"/></geometry><material name="blue"/></visual>
  </link>
  <link name="leg3_elbow_cross">
    <inertial><origin xyz="0.0 0.0 0.0" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="2e-06" ixy="0" ixz="0" iyy="2e-06" iyz="0" izz="2e-06"/></inertial>
  </link>
  <link name="leg3_forearm">
    <inertial><origin xyz="0.25 0.0 0.0" rpy="0 0 0"/><mass value="0.1"/><inertia ixx="6.250000000000001e-05" ixy="0" ixz="0" iyy="0.0020833333333333333" iyz="0" izz="0.0021458333333333334"/></inertial>
    <visual><origin xyz="0.25 0.0 0.0" rpy="0 0 0"/><geometry><box size="0.5 0.05 0.01"/></geometry><material name="orange"/></visual>
  </link>
  <link name="leg3_platform_cross">
    <inertial><origin xyz="0.0 0.0 0.0" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="2e-06" ixy="0" ixz="0" iyy="2e-06" iyz="0" izz="2e-06"/></inertial>
  </link>
  <link name="leg4_arm">
    <inertial><origin xyz="0.1 0.0 0.0" rpy="0 0 0"/><mass value="0.25"/><inertia ixx="1e-05" ixy="0" ixz="0" iyy="0.0008333333333333335" iyz="0" izz="0.0008333333333333335"/></inertial>
    <visual><origin xyz="0.1 0.0 0.0" rpy="0 0 0"/><geometry><box size="0.2 0.02 0.02"/></geometry><material name="blue"/></visual>
  </link>
  <link name="leg4_elbow_cross">
    <inertial><origin xyz="0.0 0.0 0.0" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="2e-06" ixy="0" ixz="0" iyy="2e-06" iyz="0" izz="2e-06"/></inertial>
  </link>
  <link name="leg4_forearm">
    <inertial><origin xyz="0.25 0.0 0.0" rpy="0 0 0"/><mass value="0.1"/><inertia ixx="6.250000000000001e-05" ixy="0" ixz="0" iyy="0.0020833333333333333" iyz="0" izz="0.0021458333333333334"/></inertial>
    <visual><origin xyz="0.25 0.0 0.0" rpy="0 0 0"/><geometry><box size="0.5 0.05 0.01"/></geometry><material name="orange"/></visual>
  </link>
  <link name="leg4_platform_cross">
    <inertial><origin xyz="0.0 0.0 0.0" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="2e-06" ixy="0" ixz="0" iyy="2e-06" iyz="0" izz="2e-06"/></inertial>
  </link>
  <link name="platform">
    <inertial><origin xyz="-0.05 0.0 0.0" rpy="0 0 0"/><mass value="0.3"/><inertia ixx="0.00028000000000000003" ixy="0" ixz="0" iyy="0.00028000000000000003" iyz="0" izz="0.00054"/></inertial>
    <visual><origin xyz="-0.05 0.0 0.0" rpy="0 0 0"/><geometry><cylinder radius="0.06" length="0.01"/></geometry><material name="grey"/></visual>
  </link>
  <joint name="leg1_motor" type="revolute">
    <parent link="base"/><child link="leg1_arm"/>
    <origin xyz="0.2 0.0 0.0" rpy="0.0 0.5235987755982988 0.0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="10.0" velocity="50"/>
    <dynamics damping="0.005" friction="0.02"/>
  </joint>
  <joint name="leg1_elbow_t" type="revolute">
    <parent link="leg1_arm"/><child link="leg1_elbow_cross"/>
    <origin xyz="0.19999999999999998 0.0 0.0" rpy="3.141592653589793 1.391525058633054 3.141592653589793"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="0.0" velocity="50"/>
    <dynamics damping="0.0" friction="0.002"/>
  </joint>
  <joint name="leg1_elbow_w" type="revolute">
    <parent link="leg1_elbow_cross"/><child link="leg1_forearm"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="0.0" velocity="50"/>
    <dynamics damping="0.0" friction="0.002"/>
  </joint>
  <joint name="leg1_platform_w" type="revolute">
    <parent link="leg1_forearm"/><child link="leg1_platform_cross"/>
    <origin xyz="0.5000000000000001 0.0 0.0" rpy="0.0 0.0 0.0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="0.0" velocity="50"/>
    <dynamics damping="0.0" friction="0.002"/>
  </joint>
  <joint name="leg2_motor" type="revolute">
    <parent link="base"/><child link="leg2_arm"/>
    <origin xyz="0.0 0.2 0.0" rpy="0.0 0.5235987755982988 1.5707963267948966"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="10.0" velocity="50"/>
    <dynamics damping="0.005" friction="0.02"/>
  </joint>
  <joint name="leg2_elbow_t" type="revolute">
    <parent link="leg2_arm"/><child link="leg2_elbow_cross"/>
    <origin xyz="0.19999999999999998 0.0 0.0" rpy="-3.141592653589793 1.391525058633054 3.141592653589793"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="0.0" velocity="50"/>
    <dynamics damping="0.0" friction="0.002"/>
  </joint>
  <joint name="leg2_elbow_w" type="revolute">
    <parent link="leg2_elbow_cross"/><child link="leg2_forearm"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="0.0" velocity="50"/>
    <dynamics damping="0.0" friction="0.002"/>
  </joint>
  <joint name="leg2_platform_w" type="revolute">
    <parent link="leg2_forearm"/><child link="leg2_platform_cross"/>
    <origin xyz="0.5000000000000001 0.0 0.0" rpy="0.0 0.0 0.0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="0.0" velocity="50"/>
    <dynamics damping="0.0" friction="0.002"/>
  </joint>
  <joint name="leg3_motor" type="revolute">
    <parent link="base"/><child link="leg3_arm"/>
    <origin xyz="-0.2 0.0 0.0" rpy="0.0 0.5235987755982988 3.141592653589793"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="10.0" velocity="50"/>
    <dynamics damping="0.005" friction="0.02"/>
  </joint>
  <joint name="leg3_elbow_t" type="revolute">
    <parent link="leg3_arm"/><child link="leg3_elbow_cross"/>
    <origin xyz="0.19999999999999998 0.0 0.0" rpy="3.141592653589793 1.391525058633054 3.141592653589793"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="0.0" velocity="50"/>
    <dynamics damping="0.0" friction="0.002"/>
  </joint>
  <joint name="leg3_elbow_w" type="revolute">
    <parent link="leg3_elbow_cross"/><child link="leg3_forearm"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="0.0" velocity="50"/>
    <dynamics damping="0.0" friction="0.002"/>
  </joint>
  <joint name="leg3_platform_w" type="revolute">
    <parent link="leg3_forearm"/><child link="leg3_platform_cross"/>
    <origin xyz="0.5000000000000001 0.0 0.0" rpy="0.0 0.0 0.0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="0.0" velocity="50"/>
    <dynamics damping="0.0" friction="0.002"/>
  </joint>
  <joint name="leg4_motor" type="revolute">
    <parent link="base"/><child link="leg4_arm"/>
    <origin xyz="0.0 -0.2 0.0" rpy="0.0 0.5235987755982988 -1.5707963267948968"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="10.0" velocity="50"/>
    <dynamics damping="0.005" friction="0.02"/>
  </joint>
  <joint name="leg4_elbow_t" type="revolute">
    <parent link="leg4_arm"/><child link="leg4_elbow_cross"/>
    <origin xyz="0.19999999999999998 0.0 0.0" rpy="-3.141592653589793 1.391525058633054 -3.141592653589793"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="0.0" velocity="50"/>
    <dynamics damping="0.0" friction="0.002"/>
  </joint>
  <joint name="leg4_elbow_w" type="revolute">
    <parent link="leg4_elbow_cross"/><child link="leg4_forearm"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="0.0" velocity="50"/>
    <dynamics damping="0.0" friction="0.002"/>
  </joint>
  <joint name="leg4_platform_w" type="revolute">
    <parent link="leg4_forearm"/><child link="leg4_platform_cross"/>
    <origin xyz="0.5000000000000001 0.0 0.0" rpy="0.0 0.0 0.0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="0.0" velocity="50"/>
    <dynamics damping="0.0" friction="0.002"/>
  </joint>
  <joint name="leg1_platform_t" type="revolute">
    <parent link="leg1_platform_cross"/><child link="platform"/>
    <origin xyz="0.0 0.0 0.0" rpy="3.141592653589793 -0.8679262830347554 3.141592653589793"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="0.0" velocity="50"/>
    <dynamics damping="0.0" friction="0.002"/>
  </joint>
  <loop_joint name="leg2_platform_t" type="revolute">
    <link1 link="leg2_platform_cross" xyz="0 0 0" rpy="0 0 0"/>
    <link2 link="platform" xyz="-0.05 0.05 0.0" rpy="3.141592653589793 0.8679262830347554 -1.5707963267948968"/>
    <axis xyz="0 1 0"/>
    <dynamics damping="0.0" friction="0.002"/>
  </loop_joint>
  <loop_joint name="leg3_platform_t" type="revolute">
    <link1 link="leg3_platform_cross" xyz="0 0 0" rpy="0 0 0"/>
    <link2 link="platform" xyz="-0.1 0.0 0.0" rpy="3.141592653589793 0.8679262830347554 0.0"/>
    <axis xyz="0 1 0"/>
    <dynamics damping="0.0" friction="0.002"/>
  </loop_joint>
  <loop_joint name="leg4_platform_t" type="revolute">
    <link1 link="leg4_platform_cross" xyz="0 0 0" rpy="0 0 0"/>
    <link2 link="platform" xyz="-0.05000000000000001 -0.05 0.0" rpy="3.141592653589793 0.8679262830347554 1.5707963267948963"/>
    <axis xyz="0 1 0"/>
    <dynamics damping="0.0" friction="0.002"/>
  </loop_joint>
  <transmission name="leg1_motor_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="leg1_motor"><hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface></joint>
    <actuator name="leg1_motor_motor"><mechanicalReduction>1</mechanicalReduction></actuator>
  </transmission>
  <transmission name="leg2_motor_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="leg2_motor"><hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface></joint>
    <actuator name="leg2_motor_motor"><mechanicalReduction>1</mechanicalReduction></actuator>
  </transmission>
  <transmission name="leg3_motor_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="leg3_motor"><hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface></joint>
    <actuator name="leg3_motor_motor"><mechanicalReduction>1</mechanicalReduction></actuator>
  </transmission>
  <transmission name="leg4_motor_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="leg4_motor"><hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface></joint>
    <actuator name="leg4_motor_motor"><mechanicalReduction>1</mechanicalReduction></actuator>
  </transmission>
  <task link="platform" coordinates="x y z" xyz="-0.05 0.0 0.0" rpy="0 0 0" home="0.0 0.0 -0.48149505340558957"/>
</robot>
