<?xml version="1.0" encoding="UTF-8"?>
<!-- Execute ActionPlan: one SubTree per indexed plan step, skipped (_successIf) once the
     plan monitor says the step is done. <PlanSteps/> becomes the ${plan_length} SubTrees. -->
<root BTCPP_format="4">
  <BehaviorTree ID="ExecuteActionPlan">
    <ReactiveSequence name="execute_action_plan">
      <PlanSteps/>
    </ReactiveSequence>
  </BehaviorTree>
</root>
