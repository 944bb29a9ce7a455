<?xml version="1.0"?>
<!-- The piston engine of scenarios/piston, written by hand as a robot
     description. The geometry is the same as the native mechanism's; the
     link frames are not: each is rotated (rpy origins) so that the import's
     frame arithmetic is exercised, and every visual origin is the inverse of
     its link's pose in the block at zero, which puts the mesh (written in the
     block's frame, in millimetres, hence scale 0.001) back in place.
       crank      R = Rx(0.3)                 at the origin
       crank_web  the crank's mesh on a fixed child: Ry(0.4), (10, 0, 5) mm; the
                  rod's joint hangs on it
       rod        R = Rx(pi/2)                at (0, 0, 25) mm
       piston     R = Rz(30 deg) Ry(20 deg)   at (0, 0, 110) mm
       bore       the cylinder's axis frame, fixed to the block: Rz(0.5) Rx(pi/2) at
                  (0, 0, 60) mm, so the axis (the block's z) is the bore's y
     Every revolute axis is the block's y in its link's frame. URDF cannot
     close the loop (the piston sliding in the bore): piston.extras.json adds
     it as point-on-line constraints. -->
<robot name="piston">
  <material name="white_cast_iron">
    <color rgba="0.8999999761581421 0.8999999761581421 0.8799999952316284 1"/>
  </material>
  <material name="black_steel">
    <color rgba="0.03999999910593033 0.03999999910593033 0.03999999910593033 1"/>
  </material>

  <link name="block">
    <visual>
      <geometry><mesh filename="package://lctrack_piston/meshes/block.ply" scale="0.001 0.001 0.001"/></geometry>
      <material name="white_cast_iron"/>
    </visual>
  </link>

  <link name="bore"/>
  <joint name="bore_axis" type="fixed">
    <parent link="block"/>
    <child link="bore"/>
    <origin xyz="0 0 0.06" rpy="1.5707963267948966 0 0.5"/>
  </joint>

  <link name="crank"/>
  <joint name="crank" type="continuous">
    <parent link="block"/>
    <child link="crank"/>
    <origin xyz="0 0 0" rpy="0.3 0 0"/>
    <axis xyz="0 0.95533648912560598 -0.29552020666133955"/>
  </joint>

  <link name="crank_web">
    <visual>
      <origin xyz="-0.0072635182284855986 0 -0.0084994883931009298" rpy="-0.3 -0.4 0"/>
      <geometry><mesh filename="package://lctrack_piston/meshes/crank.ply" scale="0.001 0.001 0.001"/></geometry>
      <material name="black_steel"/>
    </visual>
  </link>
  <joint name="crank_web_mount" type="fixed">
    <parent link="crank"/>
    <child link="crank_web"/>
    <origin xyz="0.01 0 0.005" rpy="0 0.4 0"/>
  </joint>

  <link name="rod">
    <visual>
      <origin xyz="0 -0.025 0" rpy="-1.5707963267948966 0 0"/>
      <!-- A path relative to this file, not a package URI. -->
      <geometry><mesh filename="../meshes/rod.ply" scale="0.001 0.001 0.001"/></geometry>
      <material name="black_steel"/>
    </visual>
  </link>
  <!-- The rod hangs on the crank's fixed child: its origin is in crank_web's frame. -->
  <joint name="rod" type="continuous">
    <parent link="crank_web"/>
    <child link="rod"/>
    <origin xyz="-0.016564157027042087 0.0073880051665334888 0.013498591013930496" rpy="1.2707963267948965 -0.4 0"/>
    <axis xyz="0 0 -1"/>
  </joint>

  <link name="piston">
    <visual>
      <origin xyz="0.037622215765823558 0 -0.10336618828644993" rpy="0.18001508842834016 -0.30070969815542725 -0.55094291821151242"/>
      <geometry><mesh filename="package://lctrack_piston/meshes/piston.ply" scale="0.001 0.001 0.001"/></geometry>
      <material name="black_steel"/>
    </visual>
  </link>
  <joint name="piston" type="continuous">
    <parent link="rod"/>
    <child link="piston"/>
    <origin xyz="0 0.084999999999999992 0" rpy="-1.765753608605301 0.48911666638911705 -0.39786311404757996"/>
    <axis xyz="0.46984631039295416 0.86602540378443871 0.17101007166283433"/>
  </joint>
</robot>
