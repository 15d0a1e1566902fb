<?xml version="1.0"?>
<!-- KUKA LBR iiwa with pybullet_data's WSG-50-style gripper (kuka_iiwa/kuka_with_gripper2.sdf:
     one SDF model). The fingers are revolute: base_left/base_right_finger_joint swing the
     fingers (-0.3 / 0.3 open, 0 closed), the tip joints and the gripper's wrist joint are held
     at 0. The tool centre sits between the finger tips. -->
<scene name="kuka-gripper">
  <robot name="iiwa" urdf="pybullet_data:kuka_iiwa/kuka_with_gripper2.sdf" xyz="0 0 0.625"
         end_effector="lbr_iiwa_link_7" tcp="0 0.022 0.27" velocity_scale="0.3"
         acceleration="2.0">
    <joints names="J0 J1 J2 J3 J4 J5 J6"/>
    <home values="0 0.3 0 -1.6 0 1.2 0"/>
    <gripper joints="base_left_finger_joint base_right_finger_joint left_base_tip_joint right_base_tip_joint gripper_to_arm"
             open="-0.3 0.3 0 0 0" closed="0 0 0 0 0" touch_links="base_link"/>
  </robot>

  <obstacle name="table" urdf="pybullet_data:table/table.urdf" xyz="0.45 0 0"/>

  <object label="box_orange" xyz="0.6 -0.2 0.655" mass="0.05">
    <box size="0.05 0.05 0.06" rgba="0.95 0.5 0.1 1"/>
  </object>
  <object label="box_purple" xyz="0.55 0.1 0.655" mass="0.05">
    <box size="0.05 0.05 0.06" rgba="0.5 0.2 0.7 1"/>
  </object>

  <region name="table_area" xyz="0.55 -0.05 0.655" size="0.3 0.4 0.06"/>
  <region name="tray_left" xyz="0.45 0.4 0.655" size="0.14 0.14 0.06"/>
  <region name="tray_right" xyz="0.45 -0.4 0.655" size="0.14 0.14 0.06"/>

  <planner name="RRTConnect" time_limit="5" simplify="true" simplify_time="0.02" resolution="0.02">
    <param name="range" value="1.0"/>
  </planner>
</scene>
