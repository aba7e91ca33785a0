<?xml version="1.0"?>
<!-- 3R arm on a base rotated by rpy (0.3, -0.5, 0.7) and moved off the origin: the joint axis
     (local +Z) is not aligned with any world axis. Link offsets include components along the axis. -->
<robot name="tilted_base">
  <link name="world_mount"/>
  <link name="base_link"/>
  <link name="link_1"/>
  <link name="link_2"/>
  <link name="link_3"/>
  <link name="tool0"/>
  <joint name="mount" type="fixed">
    <parent link="world_mount"/><child link="base_link"/>
    <origin xyz="0.2 -0.1 0.4" rpy="0.3 -0.5 0.7"/>
  </joint>
  <joint name="joint_1" type="revolute">
    <parent link="base_link"/><child link="link_1"/>
    <origin xyz="0.05 0.02 0.1" rpy="0 0 0.2"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/>
  </joint>
  <joint name="joint_2" type="revolute">
    <parent link="link_1"/><child link="link_2"/>
    <origin xyz="0.4 0.0 0.03" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/>
  </joint>
  <joint name="joint_3" type="revolute">
    <parent link="link_2"/><child link="link_3"/>
    <origin xyz="0.3 0.01 -0.02" rpy="0 0 -0.4"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/>
  </joint>
  <joint name="tool0_joint" type="fixed">
    <parent link="link_3"/><child link="tool0"/>
    <origin xyz="0.3 0 0.05" rpy="0.1 0.2 0.3"/>
  </joint>
</robot>
