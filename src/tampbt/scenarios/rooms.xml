<?xml version="1.0"?>
<!-- Rooms: a base-only cart (a mobile base, no arm, an attach gripper) carries two crates
     from room 2 (x > 0) to room 1 (x < 0) through the door in the wall between them.
     The cart is its platform's shapes alone (no URDF); a crate is picked by driving the
     cart beside it and attaching it, and carried at its own height.
     Reference: docs/robots.md, "A robot without an arm". -->
<scene name="rooms">
  <robot name="cart">
    <mobile_base x="-2.9 2.9" y="-1.9 1.9" home="-1.5 0 0" linear_velocity="0.8"
                 angular_velocity="1.2" acceleration="0.8">
      <box size="0.6 0.45 0.2" xyz="0 0 0.11" rgba="0.2 0.4 0.8 1"/>
      <box size="0.1 0.3 0.1" xyz="0.2 0 0.26" rgba="0.9 0.9 0.9 1"/>
    </mobile_base>
    <gripper type="attach" reach="0.05" lift="0.01"/>
  </robot>
  <!-- walls 0.6 m high, 0.1 m thick; the door is the gap at |y| < 0.5 in the middle wall -->
  <obstacle name="walls">
    <box size="6.2 0.1 0.6" xyz="0 2.05 0.3" rgba="0.75 0.7 0.6 1"/>
    <box size="6.2 0.1 0.6" xyz="0 -2.05 0.3" rgba="0.75 0.7 0.6 1"/>
    <box size="0.1 4.2 0.6" xyz="-3.05 0 0.3" rgba="0.75 0.7 0.6 1"/>
    <box size="0.1 4.2 0.6" xyz="3.05 0 0.3" rgba="0.75 0.7 0.6 1"/>
    <box size="0.1 1.5 0.6" xyz="0 1.25 0.3" rgba="0.6 0.55 0.45 1"/>
    <box size="0.1 1.5 0.6" xyz="0 -1.25 0.3" rgba="0.6 0.55 0.45 1"/>
  </obstacle>
  <object label="crate_a" xyz="1.8 1.0 0.15" mass="2">
    <box size="0.3 0.3 0.3" rgba="0.85 0.45 0.1 1"/>
  </object>
  <object label="crate_b" xyz="1.8 -1.0 0.15" mass="2">
    <box size="0.3 0.3 0.3" rgba="0.1 0.6 0.3 1"/>
  </object>
  <!-- where crates rest (their origins, 0.15 m up): room 1's west part, room 2 -->
  <region name="room1_area" xyz="-2.45 0 0.15" size="0.9 3.6 0.1"/>
  <region name="room2_area" xyz="1.55 0 0.15" size="2.7 3.7 0.1"/>
  <!-- where the base stands in each room; a move drives to the centre -->
  <region name="at_room1" xyz="-1.5 0 0" size="2.9 3.9 0"/>
  <region name="at_room2" xyz="1.5 0 0" size="2.9 3.9 0"/>
  <planner name="RRTConnect" time_limit="5" simplify_time="0.1" resolution="0.02">
    <param name="range" value="1.0"/>
  </planner>
  <collision self_samples="0"/>
  <camera yaw="0" pitch="-70" distance="7" target="0 0 0"/>
</scene>
