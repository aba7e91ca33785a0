<?xml version="1.0"?>
<!-- Two prismatic joints along world X then Y (no revolute joint): the plane is XY. -->
<robot name="gantry">
  <link name="base_link"/>
  <link name="carriage"/>
  <link name="slider"/>
  <link name="tool0"/>
  <joint name="x_axis" type="prismatic">
    <parent link="base_link"/><child link="carriage"/>
    <origin xyz="0 0 0.5" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.5" upper="0.5" effort="1" velocity="1"/>
  </joint>
  <joint name="y_axis" type="prismatic">
    <parent link="carriage"/><child link="slider"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="0.8" effort="1" velocity="1"/>
  </joint>
  <joint name="tool0_joint" type="fixed">
    <parent link="slider"/><child link="tool0"/>
    <origin xyz="0.05 0.1 -0.2" rpy="0 0 0"/>
  </joint>
</robot>
