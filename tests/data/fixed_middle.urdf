<?xml version="1.0"?>
<!-- XY arm with fixed joints in the middle of the chain: a mount rotated about the normal and
     offset along it, and a flange turned upside down (rpy pi about X) so that joint_3's local +Z is
     world -Z. The tip sits 0.07 m above its link along the normal. -->
<robot name="fixed_middle">
  <link name="base_link"/>
  <link name="link_1"/>
  <link name="mount_1"/>
  <link name="link_2"/>
  <link name="flange_2"/>
  <link name="link_3"/>
  <link name="tool0"/>
  <joint name="joint_1" type="revolute">
    <parent link="base_link"/><child link="link_1"/>
    <origin xyz="0.05 -0.03 0.1" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/>
  </joint>
  <joint name="mount_1_joint" type="fixed">
    <parent link="link_1"/><child link="mount_1"/>
    <origin xyz="0.2 0.05 0.1" rpy="0 0 0.4"/>
  </joint>
  <joint name="joint_2" type="revolute">
    <parent link="mount_1"/><child link="link_2"/>
    <origin xyz="0.15 0 -0.05" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/>
  </joint>
  <joint name="flange_2_joint" type="fixed">
    <parent link="link_2"/><child link="flange_2"/>
    <origin xyz="0.3 0 0.02" rpy="3.141592653589793 0 0"/>
  </joint>
  <joint name="joint_3" type="revolute">
    <parent link="flange_2"/><child link="link_3"/>
    <origin xyz="0.05 0.01 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/>
  </joint>
  <joint name="tool0_joint" type="fixed">
    <parent link="link_3"/><child link="tool0"/>
    <origin xyz="0.25 0 0.07" rpy="0 0 0"/>
  </joint>
</robot>
