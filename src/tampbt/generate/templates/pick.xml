<?xml version="1.0" encoding="UTF-8"?>
<!-- Pick Action Level Behavior: object at its nominal pose, else ReplanMotion; gripper holds
     the object, else the pick motions (<Motions/>). Reactive: the object is watched while
     the arm moves towards it (ObjectAtPose also holds once the object is in the gripper),
     so a nudged object halts the motion and its grasp is replanned from where the arm is. -->
<root BTCPP_format="4">
  <BehaviorTree ID="${tree_id}">
    <ReactiveSequence name="${tree_id}">
      <Fallback name="precondition">
        <ObjectAtPose name="object_at_nominal_pose" object="${object}" pose="${pose}" tolerance="0.02"/>
        <ReplanMotion name="replan_motion" step="${step}"/>
      </Fallback>
      <Fallback name="postcondition">
        <IsHolding name="is_holding" object="${object}"/>
        <Sequence name="pick">
          <Motions/>
        </Sequence>
      </Fallback>
    </ReactiveSequence>
  </BehaviorTree>
</root>
