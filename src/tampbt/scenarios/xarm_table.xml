<?xml version="1.0"?>
<!-- UFACTORY xArm6 with its gripper (pybullet_data) at a table. The gripper is one drive
     joint; its five linkage joints are URDF <mimic> joints, found and driven with it. The
     URDF has no tool-centre link: tcp is the point between the finger pads, 0.16 m along
     link6's z axis. -->
<scene name="xarm-table">
  <robot name="xarm" urdf="pybullet_data:xarm/xarm6_with_gripper.urdf" xyz="0 0 0.625"
         end_effector="link6" tcp="0 0 0.16" velocity_scale="0.5" acceleration="3.0">
    <joints names="joint1 joint2 joint3 joint4 joint5 joint6"/>
    <home values="0 -0.6 -0.5 0 1.1 0"/>
    <gripper joints="drive_joint" open="0" closed="0.85" force="2"
             touch_links="xarm_gripper_base_link"/>
  </robot>

  <obstacle name="table" urdf="pybullet_data:table/table.urdf" xyz="0.45 0 0"/>

  <!-- Boxes 6 cm tall: the fingers reach 1.6 cm below the tool centre. -->
  <object label="box_red" xyz="0.42 -0.12 0.655" mass="0.05">
    <box size="0.04 0.04 0.06" rgba="0.85 0.1 0.1 1"/>
  </object>
  <object label="box_green" xyz="0.38 0.12 0.655" mass="0.05">
    <box size="0.04 0.04 0.06" rgba="0.1 0.7 0.2 1"/>
  </object>

  <region name="table_area" xyz="0.4 0 0.655" size="0.3 0.4 0.06"/>
  <!-- Trays on the table top, left and right (place at the region centre's height: the
       box origin 3 cm above the table). -->
  <region name="tray_left" xyz="0.3 0.32 0.655" size="0.14 0.14 0.06"/>
  <region name="tray_right" xyz="0.3 -0.32 0.655" size="0.14 0.14 0.06"/>

  <planner name="RRTConnect" time_limit="5" simplify="true" simplify_time="0.02" resolution="0.02">
    <param name="range" value="1.0"/>
  </planner>
</scene>
