<?xml version="1.0"?>
<!-- Only fixed joints: nothing moves. -->
<robot name="no_movable_joint">
  <link name="base_link"/>
  <link name="tool0"/>
  <joint name="tool0_joint" type="fixed">
    <parent link="base_link"/><child link="tool0"/>
    <origin xyz="0.3 0 0" rpy="0 0 0"/>
  </joint>
</robot>
