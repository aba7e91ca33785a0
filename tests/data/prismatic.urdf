<?xml version="1.0"?>
<!-- R-P-R arm in the XY plane: joint_2 slides link_2 along link_1's x axis by 0..0.3 m. -->
<robot name="rpr_arm">
  <link name="base_link"/>
  <link name="link_1"/>
  <link name="link_2"/>
  <link name="link_3"/>
  <link name="tool0"/>
  <joint name="joint_1" type="revolute">
    <parent link="base_link"/><child link="link_1"/>
    <origin xyz="0.1 -0.1 0.2" rpy="0 0 0.3"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/>
  </joint>
  <joint name="joint_2" type="prismatic">
    <parent link="link_1"/><child link="link_2"/>
    <origin xyz="0.3 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="0" upper="0.3" effort="1" velocity="1"/>
  </joint>
  <joint name="joint_3" type="revolute">
    <parent link="link_2"/><child link="link_3"/>
    <origin xyz="0.1 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/>
  </joint>
  <joint name="tool0_joint" type="fixed">
    <parent link="link_3"/><child link="tool0"/>
    <origin xyz="0.25 0 0" rpy="0 0 0"/>
  </joint>
</robot>
