<?xml version="1.0"?>
<!-- A fuzz seed: primitives, several visuals, a prismatic joint with limits,
     a mimic tag, a fixed link and a texture. -->
<robot name="prims">
  <material name="red"><color rgba="1 0 0 1"/></material>
  <material name="tex"><color rgba="1 1 1 1"/><texture filename="wood.png"/></material>
  <link name="base"><visual><origin xyz="0 0 0.02" rpy="0 0.1 0"/><geometry><box size="0.2 0.1 0.05"/></geometry><material name="red"/></visual></link>
  <link name="slider">
    <visual><origin xyz="0 0 0.1"/><geometry><sphere radius="0.03"/></geometry><material name="tex"/></visual>
    <visual><geometry><cylinder radius="0.01" length="0.2"/></geometry></visual>
  </link>
  <link name="tool"><visual><geometry><mesh filename="package://lctrack_piston/meshes/piston.ply" scale="0.001 0.002 0.001"/></geometry></visual></link>
  <link name="tip"/>
  <joint name="slide" type="prismatic"><parent link="base"/><child link="slider"/>
    <origin xyz="0 0 0.05"/><axis xyz="1 0 0"/><limit lower="-0.1" upper="0.2" effort="1" velocity="1"/></joint>
  <joint name="wrist" type="revolute"><parent link="slider"/><child link="tool"/>
    <origin xyz="0 0 0.2" rpy="1.5707963 0 0"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/>
    <mimic joint="slide" multiplier="3" offset="0.1"/></joint>
  <joint name="tip_mount" type="fixed"><parent link="tool"/><child link="tip"/><origin xyz="0 0 0.05"/></joint>
</robot>
