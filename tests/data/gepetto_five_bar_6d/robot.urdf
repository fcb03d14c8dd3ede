<?xml version="1.0"?>
<!-- A five-bar linkage in the x-z plane, written in the layout of a CAD export for toolbox-parallel-robots:
     the open tree in URDF (at q = 0 the proximal links lean out by 0.3 rad and the distal links in by 0.6 rad, and the tips miss each other by 3.6 cm),
     the loop closure and the motors in robot.yaml beside it. Each tip ends in a revolute joint carrying a small sphere; the spheres are welded (a '6d' pair), so the pair of tip joints turns freely together: an idle DOF that moves neither a motor nor the effector. Mesh files are referenced but not shipped. -->
<robot name="gepetto_five_bar_6d">
<link name="built">
  <visual>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <geometry><mesh filename="package://gepetto_five_bar/meshes/built.stl"/></geometry>
  </visual>
  <collision>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <geometry><mesh filename="package://gepetto_five_bar/meshes/built.stl"/></geometry>
  </collision>
  <inertial>
    <origin xyz="0 0 0.02" rpy="0 0 0"/>
    <mass value="2.0"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>
  </inertial>
</link>
<link name="rod1">
  <visual>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <geometry><mesh filename="package://gepetto_five_bar/meshes/rod.stl"/></geometry>
  </visual>
  <collision>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <geometry><mesh filename="package://gepetto_five_bar/meshes/rod.stl"/></geometry>
  </collision>
  <inertial>
    <origin xyz="0 0 -0.1" rpy="0 0 0"/>
    <mass value="0.3"/>
    <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="1e-05"/>
  </inertial>
</link>
<link name="rod1_2">
  <visual>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <geometry><mesh filename="package://gepetto_five_bar/meshes/rod.stl"/></geometry>
  </visual>
  <collision>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <geometry><mesh filename="package://gepetto_five_bar/meshes/rod.stl"/></geometry>
  </collision>
  <inertial>
    <origin xyz="0 0 -0.125" rpy="0 0 0"/>
    <mass value="0.25"/>
    <inertia ixx="0.0013020833333333333" ixy="0" ixz="0" iyy="0.0013020833333333333" iyz="0" izz="1e-05"/>
  </inertial>
</link>
<joint name="mot1" type="revolute">
  <origin xyz="-0.1 0 0" rpy="0 0.3 0"/>
  <parent link="built"/>
  <child link="rod1"/>
  <axis xyz="0 1 0"/>
  <limit effort="5" velocity="20"/>
  <joint_properties friction="0.0"/>
</joint>
<joint name="free1" type="revolute">
  <origin xyz="0 0 -0.2" rpy="0 -0.9 0"/>
  <parent link="rod1"/>
  <child link="rod1_2"/>
  <axis xyz="0 1 0"/>
  <limit effort="5" velocity="20"/>
  <joint_properties friction="0.0"/>
</joint>
<link name="sphere1">
  <inertial>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <mass value="0.05"/>
    <inertia ixx="2e-06" ixy="0" ixz="0" iyy="2e-06" iyz="0" izz="2e-06"/>
  </inertial>
</link>
<joint name="closedloop1_A" type="revolute">
  <origin xyz="0 0 -0.25" rpy="0 0 0"/>
  <parent link="rod1_2"/>
  <child link="sphere1"/>
  <axis xyz="0 1 0"/>
  <limit effort="5" velocity="20"/>
</joint>
<link name="rod2">
  <visual>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <geometry><mesh filename="package://gepetto_five_bar/meshes/rod.stl"/></geometry>
  </visual>
  <collision>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <geometry><mesh filename="package://gepetto_five_bar/meshes/rod.stl"/></geometry>
  </collision>
  <inertial>
    <origin xyz="0 0 -0.1" rpy="0 0 0"/>
    <mass value="0.3"/>
    <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="1e-05"/>
  </inertial>
</link>
<link name="rod2_2">
  <visual>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <geometry><mesh filename="package://gepetto_five_bar/meshes/rod.stl"/></geometry>
  </visual>
  <collision>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <geometry><mesh filename="package://gepetto_five_bar/meshes/rod.stl"/></geometry>
  </collision>
  <inertial>
    <origin xyz="0 0 -0.125" rpy="0 0 0"/>
    <mass value="0.25"/>
    <inertia ixx="0.0013020833333333333" ixy="0" ixz="0" iyy="0.0013020833333333333" iyz="0" izz="1e-05"/>
  </inertial>
</link>
<joint name="mot2" type="revolute">
  <origin xyz="0.1 0 0" rpy="0 -0.3 0"/>
  <parent link="built"/>
  <child link="rod2"/>
  <axis xyz="0 1 0"/>
  <limit effort="5" velocity="20"/>
  <joint_properties friction="0.0"/>
</joint>
<joint name="free2" type="revolute">
  <origin xyz="0 0 -0.2" rpy="0 0.9 0"/>
  <parent link="rod2"/>
  <child link="rod2_2"/>
  <axis xyz="0 1 0"/>
  <limit effort="5" velocity="20"/>
  <joint_properties friction="0.0"/>
</joint>
<link name="sphere2">
  <inertial>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <mass value="0.05"/>
    <inertia ixx="2e-06" ixy="0" ixz="0" iyy="2e-06" iyz="0" izz="2e-06"/>
  </inertial>
</link>
<joint name="closedloop1_B" type="revolute">
  <origin xyz="0 0 -0.25" rpy="0 0 0"/>
  <parent link="rod2_2"/>
  <child link="sphere2"/>
  <axis xyz="0 1 0"/>
  <limit effort="5" velocity="20"/>
</joint>
<link name="effector">
</link>
<joint name="effector_frame" type="fixed">
  <origin xyz="0 0 -0.25" rpy="0 0 0"/>
  <parent link="rod1_2"/>
  <child link="effector"/>
</joint>
</robot>
