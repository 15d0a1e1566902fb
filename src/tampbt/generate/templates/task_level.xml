<?xml version="1.0" encoding="UTF-8"?>
<!-- Task Level Behavior (the main tree). Fixed structure; see docs/generate.md.
     Placeholders: ${plan_length}. -->
<root BTCPP_format="4" main_tree_to_execute="MainTree">
  <BehaviorTree ID="MainTree">
    <SubTree ID="TaskLevelBehavior" name="TaskLevelBehavior" _autoremap="true"/>
  </BehaviorTree>
  <BehaviorTree ID="TaskLevelBehavior">
    <ReactiveSequence name="task_level_behavior">
      <Fallback name="task_precondition">
        <PlanConsistent name="plan_consistent" plan_step="{plan_step}" reason="{replan_reason}"/>
        <ReplanTasks name="replan_tasks" reason="{replan_reason}"/>
      </Fallback>
      <!-- reactive: a goal reached by someone else halts the plan's execution at once -->
      <ReactiveFallback name="task_postcondition">
        <GoalReached name="goal_reached"/>
        <SubTree ID="ExecuteActionPlan" name="ExecuteActionPlan" _autoremap="true"/>
      </ReactiveFallback>
    </ReactiveSequence>
  </BehaviorTree>
</root>
