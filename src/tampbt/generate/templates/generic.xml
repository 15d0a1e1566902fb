<?xml version="1.0" encoding="UTF-8"?>
<!-- Generic Action Level Behavior (arm and user-defined actions), derived from the PDDL:
     ground preconditions hold, else ReplanMotion; ground effects hold, else the action's
     motions (<Motions/>). -->
<root BTCPP_format="4">
  <BehaviorTree ID="${tree_id}">
    <Sequence name="${tree_id}">
      <Fallback name="precondition">
        <StateHolds name="preconditions_hold" literals="${preconditions}"/>
        <ReplanMotion name="replan_motion" step="${step}"/>
      </Fallback>
      <Fallback name="postcondition">
        <StateHolds name="effects_hold" literals="${effects}"/>
        <Sequence name="${kind}">
          <Motions/>
        </Sequence>
      </Fallback>
    </Sequence>
  </BehaviorTree>
</root>
