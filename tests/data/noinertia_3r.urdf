<?xml version="1.0"?>
<robot name="noinertia">
<link name="base"/>
<link name="n0"><visual><origin xyz="0.2 0 0" rpy="0 1.5708 0"/><geometry><cylinder radius="0.015" length="0.4"/></geometry></visual><collision><origin xyz="0.2 0 0" rpy="0 1.5708 0"/><geometry><cylinder radius="0.015" length="0.4"/></geometry></collision></link>
<joint name="nj0" type="revolute"><parent link="base"/><child link="n0"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="10" velocity="2"/></joint>
<link name="n1"><visual><origin xyz="0.15 0 0" rpy="0 1.5708 0"/><geometry><cylinder radius="0.015" length="0.3"/></geometry></visual><collision><origin xyz="0.15 0 0" rpy="0 1.5708 0"/><geometry><cylinder radius="0.015" length="0.3"/></geometry></collision></link>
<joint name="nj1" type="revolute"><parent link="n0"/><child link="n1"/><origin xyz="0.4 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="10" velocity="2"/></joint>
<link name="n2"><visual><origin xyz="0.15 0 0" rpy="0 1.5708 0"/><geometry><cylinder radius="0.015" length="0.3"/></geometry></visual><collision><origin xyz="0.15 0 0" rpy="0 1.5708 0"/><geometry><cylinder radius="0.015" length="0.3"/></geometry></collision></link>
<joint name="nj2" type="revolute"><parent link="n1"/><child link="n2"/><origin xyz="0.3 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="10" velocity="2"/></joint>
<link name="tool0"></link>
<joint name="tf" type="fixed"><parent link="n2"/><child link="tool0"/><origin xyz="0.3 0 0" rpy="0 0 0"/></joint>
</robot>
