<?xml version="1.0"?>
<!-- KUKA LBR iiwa (no gripper: the flange "grasps", as a suction cup would) at a table. -->
<scene name="kuka-table">
  <robot name="iiwa" urdf="pybullet_data:kuka_iiwa/model.urdf" xyz="0 0 0.625"
         end_effector="lbr_iiwa_link_7" velocity_scale="0.2" acceleration="2.0">
    <joints names="lbr_iiwa_joint_1 lbr_iiwa_joint_2 lbr_iiwa_joint_3 lbr_iiwa_joint_4 lbr_iiwa_joint_5 lbr_iiwa_joint_6 lbr_iiwa_joint_7"/>
    <home values="0 0.3 0 -1.6 0 1.2 0"/>
  </robot>

  <obstacle name="table" urdf="pybullet_data:table/table.urdf" xyz="0.45 0 0"/>
  <obstacle name="shelf" xyz="0.45 0.45 0.625">
    <box size="0.30 0.20 0.02" xyz="0 0 0.25" rgba="0.55 0.35 0.2 1"/>
    <box size="0.02 0.20 0.25" xyz="-0.14 0 0.125" rgba="0.45 0.28 0.15 1"/>
    <box size="0.02 0.20 0.25" xyz="0.14 0 0.125" rgba="0.45 0.28 0.15 1"/>
  </obstacle>

  <!-- Flange grasps: the flange face just above the top face, link 7 z pointing down. -->
  <object label="box_orange" xyz="0.6 -0.2 0.655" mass="0.1">
    <box size="0.06 0.06 0.06" rgba="0.95 0.5 0.1 1"/>
    <grasp name="top" xyz="0 0 0.085" quat="1 0 0 0"/>
  </object>
  <object label="box_purple" xyz="0.5 0.05 0.655" mass="0.1">
    <box size="0.06 0.06 0.06" rgba="0.5 0.2 0.7 1"/>
    <grasp name="top" xyz="0 0 0.085" quat="1 0 0 0"/>
  </object>

  <region name="table_area" xyz="0.55 -0.1 0.655" size="0.4 0.4 0.06"/>
  <region name="shelf_top" xyz="0.45 0.45 0.915" size="0.26 0.16 0.06"/>

  <planner name="RRTConnect" time_limit="5" simplify="true" simplify_time="0.02" resolution="0.02">
    <param name="range" value="1.0"/>
  </planner>
  <query name="reach" start="home" goal="-0.5 0.8 0 -1.0 0 1.3 0"/>
</scene>
