<?xml version="1.0"?>
<!-- A fixed Panda, a table and a 22 cm tray. Two 4 cm cubes already stand on the tray,
     5 cm either side of its centre line; a third waits on the table. The tray has room
     for the third (e.g. 8 cm from the centre, across the line of the other two), but a
     grid of footprint-sized slots or a few random samples find none.
     Fixture of tests/test_tamp_placements.py (issue #12 item 2). -->
<scene name="tray">
  <robot name="panda" urdf="pybullet_data:franka_panda/panda.urdf" xyz="0 0 0.625"
         end_effector="panda_grasptarget" acceleration="3.0">
    <joints names="panda_joint1 panda_joint2 panda_joint3 panda_joint4 panda_joint5 panda_joint6 panda_joint7"/>
    <home values="0 -0.785 0 -2.356 0 1.571 0.785"/>
    <gripper joints="panda_finger_joint1 panda_finger_joint2" open="0.04" closed="0.0"
             touch_links="panda_hand"/>
  </robot>

  <obstacle name="table" urdf="pybullet_data:table/table.urdf" xyz="0.45 0 0"/>
  <obstacle name="tray_board" xyz="0.5 0.2 0.63">
    <box size="0.22 0.22 0.01" rgba="0.7 0.7 0.72 1"/>
  </obstacle>

  <object label="cube_a" xyz="0.45 0.2 0.655" mass="0.05">
    <box size="0.04 0.04 0.04" rgba="0.85 0.1 0.1 1"/>
  </object>
  <object label="cube_b" xyz="0.55 0.2 0.655" mass="0.05">
    <box size="0.04 0.04 0.04" rgba="0.1 0.3 0.9 1"/>
  </object>
  <object label="cube_c" xyz="0.5 -0.2 0.645" mass="0.05">
    <box size="0.04 0.04 0.04" rgba="0.1 0.7 0.2 1"/>
  </object>

  <region name="table_area" xyz="0.5 -0.2 0.645" size="0.3 0.3 0.04"/>
  <region name="tray_area" xyz="0.5 0.2 0.655" size="0.22 0.22 0.04"/>

  <planner name="RRTConnect" time_limit="5" simplify="true" simplify_time="0.02" resolution="0.02">
    <param name="range" value="1.0"/>
  </planner>
</scene>
