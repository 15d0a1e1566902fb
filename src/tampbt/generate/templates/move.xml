<?xml version="1.0" encoding="UTF-8"?>
<!-- Move Action Level Behavior: base in the region it starts from (empty: anywhere), else
     ReplanMotion; base in the target region, else drive (<Motions/>; AlwaysSuccess for a
     robot without a mobile base). -->
<root BTCPP_format="4">
  <BehaviorTree ID="${tree_id}">
    <Sequence name="${tree_id}">
      <Fallback name="precondition">
        <RobotAtRegion name="robot_at_start" region="${from_region}"/>
        <ReplanMotion name="replan_motion" step="${step}"/>
      </Fallback>
      <Fallback name="postcondition">
        <RobotAtRegion name="robot_at_target" region="${region}"/>
        <Sequence name="move">
          <Motions/>
        </Sequence>
      </Fallback>
    </Sequence>
  </BehaviorTree>
</root>
