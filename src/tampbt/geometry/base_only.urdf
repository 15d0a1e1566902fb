<?xml version="1.0"?>
<!-- The robot of a base-only scene robot given by its platform shapes alone
     (docs/robots.md, "A robot without an arm"): one link, no geometry, at the base frame. -->
<robot name="base_only">
  <link name="base_frame">
    <inertial>
      <mass value="1"/>
      <origin xyz="0 0 0"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>
    </inertial>
  </link>
</robot>
