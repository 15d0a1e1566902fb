<?xml version="1.0"?>
<!-- Interfacing layer of the bartender: what each PDDL object, predicate and action means
     in the `bartender` scene. Reference: docs/tamp.md -->
<tamp name="bartender" seed="0" max_task_replans="5">
  <files domain="bartender_domain.pddl" problem="bartender_problem.pddl" scene="bartender"/>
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
    <pick name="pick" robot="?r" object="?d" region="?p" approach="0.08" lift="0.06"/>
    <place name="place" robot="?r" object="?d" region="?p" placements="16" lift="0.06"/>
  </actions>
</tamp>
