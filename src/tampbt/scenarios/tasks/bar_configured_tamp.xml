<?xml version="1.0"?>
<!-- Bar, explicit configurations (the ktmpb style): the cola from the shelf to the counter,
     every ground action given its configurations instead of IK (arm joint values of the
     bartender's Panda, base x y yaw), and task planning restricted to these ground actions
     (only="true": every other grounding is forbidden). Reference: docs/tamp.md,
     "Explicit configurations". -->
<tamp name="bar-configured" seed="0" max_task_replans="2">
  <files domain="bartender_domain.pddl" problem="bar_configured_problem.pddl" scene="bartender"/>
  <objects>
    <robot pddl="rob" scene="panda"/>
    <object pddl="cola" scene="drink_cola"/>
    <object pddl="water" scene="drink_water"/>
    <object pddl="juice" scene="drink_juice"/>
    <region pddl="start" scene="at_start"/>
    <region pddl="shelf" scene="shelf_board" base="at_shelf"/>
    <region pddl="counter" scene="serve_area" base="at_counter"/>
    <region pddl="table" scene="side_table" base="at_table"/>
  </objects>
  <predicates>
    <predicate name="on" test="object-in-region"/>
    <predicate name="holding" test="holding"/>
    <predicate name="hand-empty" test="hand-empty"/>
    <predicate name="robot-at" test="robot-at-region"/>
  </predicates>
  <actions>
    <move name="move" robot="?r" from="?from" to="?to"/>
    <pick name="pick" robot="?r" object="?d" region="?p"/>
    <place name="place" robot="?r" object="?d" region="?p"/>
  </actions>
  <configurations only="true">
    <configured action="(move rob start shelf)" base="1.0 0 0"/>
    <configured action="(pick rob cola shelf)"
                pre="-0.0561 0.1971 -0.4179 -1.4252 0.0796 1.6056 0.3158"
                configuration="-0.0437 0.1768 -0.4121 -1.6554 0.0727 1.817 0.3176"
                after="-0.0512 0.1858 -0.4161 -1.4909 0.075 1.6609 0.3177"/>
    <configured action="(move rob shelf counter)" base="-1.05 0 3.14159"/>
    <configured action="(place rob cola counter)"
                pre="-0.0002 -0.2967 0.0201 -1.5279 0.0062 1.2313 0.8062"
                configuration="0.0002 -0.3862 0.0196 -1.7816 0.0075 1.3955 0.8047"
                after="-0.0002 -0.2967 0.0201 -1.5279 0.0062 1.2313 0.8062"/>
  </configurations>
</tamp>
