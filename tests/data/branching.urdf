<?xml version="1.0"?>
<!-- A tree: after joint_1 (about Z) the chain splits into branch A (joint_a about Z, planar,
     tip_a) and branch B (joint_b about X, not planar with joint_1, tip_b). Without tip= it is
     refused; with tip="tip_a" branch B is locked. -->
<robot name="branching">
  <link name="base_link"/>
  <link name="link_1"/>
  <link name="link_a"/>
  <link name="tip_a"/>
  <link name="link_b"/>
  <link name="tip_b"/>
  <joint name="joint_1" type="revolute">
    <parent link="base_link"/><child link="link_1"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/>
  </joint>
  <joint name="joint_b" type="revolute">
    <parent link="link_1"/><child link="link_b"/>
    <origin xyz="0.4 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
  <joint name="tip_b_joint" type="fixed">
    <parent link="link_b"/><child link="tip_b"/>
    <origin xyz="0.2 0 0.1" rpy="0 0 0"/>
  </joint>
  <joint name="joint_a" type="revolute">
    <parent link="link_1"/><child link="link_a"/>
    <origin xyz="0.4 0.05 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/>
  </joint>
  <joint name="tip_a_joint" type="fixed">
    <parent link="link_a"/><child link="tip_a"/>
    <origin xyz="0.3 0 0" rpy="0 0 0"/>
  </joint>
</robot>
