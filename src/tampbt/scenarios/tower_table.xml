<?xml version="1.0"?>
<!-- Franka Panda on a table with three blocks to stack into a tower. The regions on_block_*
     sit on top of their block and follow it (docs/scene.md, "Stacking"). -->
<scene name="tower-table">
  <robot name="panda" urdf="pybullet_data:franka_panda/panda.urdf" xyz="0 0 0.625"
         end_effector="panda_grasptarget" acceleration="3.0">
    <joints names="panda_joint1 panda_joint2 panda_joint3 panda_joint4 panda_joint5 panda_joint6 panda_joint7"/>
    <home values="0 -0.785 0 -2.356 0 1.571 0.785"/>
    <gripper joints="panda_finger_joint1 panda_finger_joint2" open="0.04" closed="0.0"
             touch_links="panda_hand"/>
  </robot>

  <obstacle name="table" urdf="pybullet_data:table/table.urdf" xyz="0.45 0 0"/>

  <!-- 5 cm blocks resting on the table top (0.625): their origin at 0.65. -->
  <object label="block_a" xyz="0.38 0.28 0.65" mass="0.05">
    <box size="0.05 0.05 0.05" rgba="0.85 0.15 0.1 1"/>
  </object>
  <object label="block_b" xyz="0.50 0.28 0.65" mass="0.05">
    <box size="0.05 0.05 0.05" rgba="0.95 0.7 0.1 1"/>
  </object>
  <object label="block_c" xyz="0.62 0.28 0.65" mass="0.05">
    <box size="0.05 0.05 0.05" rgba="0.15 0.35 0.9 1"/>
  </object>

  <region name="table_area" xyz="0.5 0.28 0.65" size="0.4 0.16 0.05"/>
  <region name="tower_base" xyz="0.5 -0.12 0.65" size="0.1 0.1 0.05"/>
  <!-- On top of each block: its top face (+0.025) plus half the next block (+0.025),
       in the block's upright frame; a 2 cm square, so the next block goes on its centre. -->
  <region name="on_block_a" on="block_a" xyz="0 0 0.05" size="0.02 0.02 0.05"/>
  <region name="on_block_b" on="block_b" xyz="0 0 0.05" size="0.02 0.02 0.05"/>
  <region name="on_block_c" on="block_c" xyz="0 0 0.05" size="0.02 0.02 0.05"/>

  <planner name="RRTConnect" time_limit="5" simplify="true" simplify_time="0.02" resolution="0.02">
    <param name="range" value="1.0"/>
  </planner>
  <camera yaw="50" pitch="-25" distance="1.5" target="0.35 0.05 0.85"/>
</scene>
