<?xml version="1.0"?>
<!-- A mobile Panda in a bar: drinks on a shelf, a serving counter 3 m away. The base is
     planned as (x, y, yaw) on the floor; the arm sits on a platform 0.45 m high. -->
<scene name="bartender">
  <robot name="panda" urdf="pybullet_data:franka_panda/panda.urdf" xyz="0.12 0 0.45"
         end_effector="panda_grasptarget" acceleration="3.0">
    <joints names="panda_joint1 panda_joint2 panda_joint3 panda_joint4 panda_joint5 panda_joint6 panda_joint7"/>
    <home values="0 -1.2 0 -2.6 0 1.5 0.785"/>
    <gripper joints="panda_finger_joint1 panda_finger_joint2" open="0.04" closed="0.0"
             touch_links="panda_hand"/>
    <mobile_base x="-2.5 2.5" y="-2 2" home="0 -1.3 0" linear_velocity="0.6"
                 angular_velocity="1.2" acceleration="0.6">
      <box size="0.6 0.5 0.43" xyz="0 0 0.235" rgba="0.25 0.27 0.3 1"/>
    </mobile_base>
  </robot>

  <obstacle name="floor" xyz="0 0 -0.05">
    <box size="6 5 0.1" rgba="0.55 0.45 0.35 1"/>
  </obstacle>
  <!-- Shelf against the +x wall: three boards, drinks on the middle one (0.75 m). -->
  <obstacle name="shelf" xyz="1.75 0 0">
    <box size="0.35 1.0 0.02" xyz="0 0 0.35" rgba="0.5 0.32 0.18 1"/>
    <box size="0.35 1.0 0.02" xyz="0 0 0.75" rgba="0.5 0.32 0.18 1"/>
    <box size="0.35 1.0 0.02" xyz="0 0 1.35" rgba="0.5 0.32 0.18 1"/>
    <box size="0.35 0.02 1.4" xyz="0 -0.51 0.7" rgba="0.42 0.27 0.15 1"/>
    <box size="0.35 0.02 1.4" xyz="0 0.51 0.7" rgba="0.42 0.27 0.15 1"/>
    <box size="0.02 1.04 1.4" xyz="0.185 0 0.7" rgba="0.42 0.27 0.15 1"/>
  </obstacle>
  <!-- Counter on the -x side, top at 0.9 m. -->
  <obstacle name="counter" xyz="-1.8 0 0">
    <box size="0.5 1.6 0.9" xyz="0 0 0.45" rgba="0.35 0.22 0.14 1"/>
    <box size="0.6 1.7 0.04" xyz="0 0 0.92" rgba="0.85 0.85 0.82 1"/>
  </obstacle>
  <!-- A table in the middle of the room, to drive around. -->
  <obstacle name="bar_table" xyz="0 1.3 0">
    <cylinder radius="0.35" length="0.03" xyz="0 0 0.74" rgba="0.9 0.9 0.88 1"/>
    <cylinder radius="0.04" length="0.73" xyz="0 0 0.365" rgba="0.3 0.3 0.3 1"/>
  </obstacle>

  <object label="drink_cola" xyz="1.68 -0.25 0.82" mass="0.35">
    <cylinder radius="0.032" length="0.12" rgba="0.45 0.05 0.05 1"/>
  </object>
  <object label="drink_water" xyz="1.68 0 0.82" mass="0.35">
    <cylinder radius="0.032" length="0.12" rgba="0.6 0.8 0.95 1"/>
  </object>
  <object label="drink_juice" xyz="1.68 0.25 0.82" mass="0.35">
    <cylinder radius="0.032" length="0.12" rgba="0.98 0.6 0.1 1"/>
  </object>

  <region name="shelf_board" xyz="1.7 0 0.82" size="0.25 0.9 0.12"/>
  <region name="serve_area" xyz="-1.7 0 1.0" size="0.35 1.2 0.12"/>
  <!-- Base regions: where the base frame stands to work at the shelf / the counter;
       their yaw is the base heading there. -->
  <region name="side_table" xyz="0 1.3 0.815" size="0.4 0.4 0.12"/>
  <region name="at_start" xyz="0 -1.3 0" size="0.4 0.4 0"/>
  <region name="at_table" xyz="0 0.6 0" quat="0 0 0.7071068 0.7071068" size="0.2 0.2 0"/>
  <region name="at_shelf" xyz="1.0 0 0" size="0.2 0.6 0" />
  <region name="at_counter" xyz="-1.05 0 0" quat="0 0 1 0" size="0.2 0.6 0"/>

  <planner name="RRTConnect" time_limit="5" simplify="true" simplify_time="0.02" resolution="0.02">
    <param name="range" value="1.0"/>
  </planner>
  <camera yaw="-110" pitch="-38" distance="5.2" target="0 0 0.4"/>
  <query name="drive_to_shelf" group="base" start="home" goal="1.0 0 0"/>
  <query name="drive_to_counter" group="base" start="home" goal="-1.05 0 3.14159"/>
</scene>
