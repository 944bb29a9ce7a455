<?xml version="1.0"?>
<!-- A ROS-style package holding the piston engine as a URDF (scenarios/urdf/README.md). -->
<package format="3">
  <name>lctrack_piston</name>
  <version>1.0.0</version>
  <description>The piston seed mechanism of lctrack as a URDF: package:// meshes in millimetres, rpy origins, fixed links, and the closed loop in an extras file.</description>
  <maintainer email="lctrack@example.org">lctrack</maintainer>
  <license>MIT</license>
</package>
