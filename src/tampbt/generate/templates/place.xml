<?xml version="1.0" encoding="UTF-8"?>
<!-- Place Action Level Behavior: gripper holds the object, else ReplanMotion; object in the
     target region, else the place motions (<Motions/>). -->
<root BTCPP_format="4">
  <BehaviorTree ID="${tree_id}">
    <Sequence name="${tree_id}">
      <Fallback name="precondition">
        <IsHolding name="is_holding" object="${object}"/>
        <ReplanMotion name="replan_motion" step="${step}"/>
      </Fallback>
      <Fallback name="postcondition">
        <ObjectInRegion name="object_in_region" object="${object}" region="${region}"/>
        <Sequence name="place">
          <Motions/>
        </Sequence>
      </Fallback>
    </Sequence>
  </BehaviorTree>
</root>
