<?xml version="1.0"?>
<!-- A 4-link arm in the vertical world XZ plane (joints about world +Y, the last one continuous), raised 0.8 m:
     gravity (world -z) acts in its plane, so its joints carry its weight. Links: aluminium tubes
     (planar_redundant.dynamics.tube_inertial(length, 0.02, 0.002)); <limit effort> 8 / 4 / 2 N m (none on the continuous joint).
     Written by planar_chain_urdf([0.35, 0.3, 0.25, 0.2], axis=(0, 1, 0), base_xyz=(0.1, 0.2, 0.8), ...) plus <inertial>. -->
<robot name="planar_xz_inertial">
  <link name="base_link" />
  <link name="link_1">
    <inertial>
      <origin xyz="0.175 0.0 0.0" rpy="0.0 0.0 0.0" />
      <mass value="0.225629" />
      <inertia ixx="8.16778e-05" ixy="0.0" ixz="0.0" iyy="0.00234414" iyz="0.0" izz="0.00234414" />
    </inertial>
    <visual name="link_1_visual">
      <geometry>
        <cylinder radius="0.02" length="0.35" />
      </geometry>
      <origin xyz="0.175 0.0 0.0" rpy="-0.0 1.5707963267948966 0.0" />
      <material name="colour_1" />
    </visual>
    <collision name="link_1_collision">
      <geometry>
        <cylinder radius="0.02" length="0.35" />
      </geometry>
      <origin xyz="0.175 0.0 0.0" rpy="-0.0 1.5707963267948966 0.0" />
    </collision>
  </link>
  <link name="link_2">
    <inertial>
      <origin xyz="0.15 0.0 0.0" rpy="0.0 0.0 0.0" />
      <mass value="0.193396" />
      <inertia ixx="7.00095e-05" ixy="0.0" ixz="0.0" iyy="0.00148548" iyz="0.0" izz="0.00148548" />
    </inertial>
    <visual name="link_2_visual">
      <geometry>
        <cylinder radius="0.02" length="0.3" />
      </geometry>
      <origin xyz="0.15 0.0 0.0" rpy="-0.0 1.5707963267948966 0.0" />
      <material name="colour_2" />
    </visual>
    <collision name="link_2_collision">
      <geometry>
        <cylinder radius="0.02" length="0.3" />
      </geometry>
      <origin xyz="0.15 0.0 0.0" rpy="-0.0 1.5707963267948966 0.0" />
    </collision>
  </link>
  <link name="link_3">
    <inertial>
      <origin xyz="0.125 0.0 0.0" rpy="0.0 0.0 0.0" />
      <mass value="0.161164" />
      <inertia ixx="5.83413e-05" ixy="0.0" ixz="0.0" iyy="0.000868565" iyz="0.0" izz="0.000868565" />
    </inertial>
    <visual name="link_3_visual">
      <geometry>
        <cylinder radius="0.02" length="0.25" />
      </geometry>
      <origin xyz="0.125 0.0 0.0" rpy="-0.0 1.5707963267948966 0.0" />
      <material name="colour_3" />
    </visual>
    <collision name="link_3_collision">
      <geometry>
        <cylinder radius="0.02" length="0.25" />
      </geometry>
      <origin xyz="0.125 0.0 0.0" rpy="-0.0 1.5707963267948966 0.0" />
    </collision>
  </link>
  <link name="link_4">
    <inertial>
      <origin xyz="0.1 0.0 0.0" rpy="0.0 0.0 0.0" />
      <mass value="0.128931" />
      <inertia ixx="4.6673e-05" ixy="0.0" ixz="0.0" iyy="0.000453106" iyz="0.0" izz="0.000453106" />
    </inertial>
    <visual name="link_4_visual">
      <geometry>
        <cylinder radius="0.02" length="0.2" />
      </geometry>
      <origin xyz="0.1 0.0 0.0" rpy="-0.0 1.5707963267948966 0.0" />
      <material name="colour_4" />
    </visual>
    <collision name="link_4_collision">
      <geometry>
        <cylinder radius="0.02" length="0.2" />
      </geometry>
      <origin xyz="0.1 0.0 0.0" rpy="-0.0 1.5707963267948966 0.0" />
    </collision>
  </link>
  <link name="tool0" />
  <joint name="joint_1" type="revolute">
    <parent link="base_link" />
    <child link="link_1" />
    <origin xyz="0.1 0.2 0.8" rpy="0.0 0.0 0.0" />
    <axis xyz="0.0 1.0 0.0" />
    <limit effort="8.0" velocity="10.0" lower="-3.141592653589793" upper="3.141592653589793" />
  </joint>
  <joint name="joint_2" type="revolute">
    <parent link="link_1" />
    <child link="link_2" />
    <origin xyz="0.35 0.0 0.0" rpy="0.0 0.0 0.0" />
    <axis xyz="0.0 1.0 0.0" />
    <limit effort="4.0" velocity="10.0" lower="-3.141592653589793" upper="3.141592653589793" />
  </joint>
  <joint name="joint_3" type="revolute">
    <parent link="link_2" />
    <child link="link_3" />
    <origin xyz="0.3 0.0 0.0" rpy="0.0 0.0 0.0" />
    <axis xyz="0.0 1.0 0.0" />
    <limit effort="2.0" velocity="10.0" lower="-3.141592653589793" upper="3.141592653589793" />
  </joint>
  <joint name="joint_4" type="continuous">
    <parent link="link_3" />
    <child link="link_4" />
    <origin xyz="0.25 0.0 0.0" rpy="0.0 0.0 0.0" />
    <axis xyz="0.0 1.0 0.0" />
  </joint>
  <joint name="tool0_joint" type="fixed">
    <parent link="link_4" />
    <child link="tool0" />
    <origin xyz="0.2 0.0 0.0" rpy="0.0 0.0 0.0" />
  </joint>
  <material name="colour_1">
    <color rgba="0.85 0.33 0.1 1.0" />
  </material>
  <material name="colour_2">
    <color rgba="0.0 0.45 0.74 1.0" />
  </material>
  <material name="colour_3">
    <color rgba="0.47 0.67 0.19 1.0" />
  </material>
  <material name="colour_4">
    <color rgba="0.49 0.18 0.56 1.0" />
  </material>
</robot>
