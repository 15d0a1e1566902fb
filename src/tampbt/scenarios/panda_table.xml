<?xml version="1.0"?>
<!-- Franka Panda on a table with three small objects and two shelves. -->
<scene name="panda-table">
  <robot name="panda" urdf="pybullet_data:franka_panda/panda.urdf" xyz="0 0 0.625"
         end_effector="panda_grasptarget" acceleration="3.0">
    <joints names="panda_joint1 panda_joint2 panda_joint3 panda_joint4 panda_joint5 panda_joint6 panda_joint7"/>
    <home values="0 -0.785 0 -2.356 0 1.571 0.785"/>
    <gripper joints="panda_finger_joint1 panda_finger_joint2" open="0.04" closed="0.0"
             touch_links="panda_hand"/>
  </robot>

  <obstacle name="table" urdf="pybullet_data:table/table.urdf" xyz="0.45 0 0"/>
  <!-- Two shelves standing on the table, left and right of the robot. -->
  <obstacle name="shelf_left" xyz="0.35 0.45 0.625">
    <box size="0.30 0.20 0.02" xyz="0 0 0.20" rgba="0.55 0.35 0.2 1"/>
    <box size="0.02 0.20 0.20" xyz="-0.14 0 0.10" rgba="0.45 0.28 0.15 1"/>
    <box size="0.02 0.20 0.20" xyz="0.14 0 0.10" rgba="0.45 0.28 0.15 1"/>
  </obstacle>
  <obstacle name="shelf_right" xyz="0.35 -0.45 0.625">
    <box size="0.30 0.20 0.02" xyz="0 0 0.20" rgba="0.55 0.35 0.2 1"/>
    <box size="0.02 0.20 0.20" xyz="-0.14 0 0.10" rgba="0.45 0.28 0.15 1"/>
    <box size="0.02 0.20 0.20" xyz="0.14 0 0.10" rgba="0.45 0.28 0.15 1"/>
  </obstacle>

  <object label="cube_red" xyz="0.55 -0.15 0.645" mass="0.05">
    <box size="0.04 0.04 0.04" rgba="0.85 0.1 0.1 1"/>
  </object>
  <object label="cube_blue" xyz="0.45 0.1 0.645" mass="0.05">
    <box size="0.04 0.04 0.04" rgba="0.1 0.3 0.9 1"/>
  </object>
  <object label="can_green" xyz="0.65 0.05 0.665" mass="0.08">
    <cylinder radius="0.025" length="0.08" rgba="0.1 0.7 0.2 1"/>
  </object>

  <region name="table_area" xyz="0.55 0 0.645" size="0.4 0.6 0.04"/>
  <region name="shelf_left_top" xyz="0.35 0.45 0.86" size="0.26 0.16 0.04"/>
  <region name="shelf_right_top" xyz="0.35 -0.45 0.86" size="0.26 0.16 0.04"/>

  <planner name="RRTConnect" time_limit="5" simplify="true" simplify_time="0.02" resolution="0.02">
    <param name="range" value="1.0"/>
  </planner>
  <query name="reach_over_table" start="home" goal="0.3 0.6 0.2 -1.9 -0.15 2.5 1.3"/>
</scene>
