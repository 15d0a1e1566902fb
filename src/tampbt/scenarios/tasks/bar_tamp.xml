<?xml version="1.0"?>
<!-- Bar: the bartender scene with three user-defined kinds composed from primitives
     (approach, pour, retract) besides the built-in move, pick and place. Reference:
     docs/tamp.md ("User-defined kinds") and docs/kinds.md. -->
<tamp name="bar" seed="0" max_task_replans="5">
  <files domain="bar_domain.pddl" problem="bar_problem.pddl" scene="bartender"/>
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
    <predicate name="over" test="object-above-region"/>
    <!-- pouring and poured are not mapped: bookkeeping, as the executed steps left them -->
  </predicates>
  <kinds>
    <!-- the held drink upright, 10 cm above the counter, near its edge -->
    <kind name="approach" roles="object region">
      <pose name="approach" frame="region" of="region" xyz="0.14 0 0.1" target="held"/>
    </kind>
    <!-- tilt it over the glass area, hold it there, bring it upright again -->
    <kind name="pour" roles="object region">
      <pose name="tilt" frame="region" of="region" xyz="0.14 0 0.1" rpy="0.9 0 0"
            target="held"/>
      <wait name="pouring" seconds="1.5"/>
      <pose name="upright" frame="region" of="region" xyz="0.14 0 0.1" target="held"/>
    </kind>
    <!-- back off the counter, arm at home -->
    <kind name="retract" roles="object region">
      <offset name="back_off" xyz="0 0 0.05" frame="world"/>
      <joints name="retract" values="home"/>
    </kind>
  </kinds>
  <actions>
    <move name="move" robot="?r" from="?from" to="?to"/>
    <pick name="pick" robot="?r" object="?d" region="?p" approach="0.08" lift="0.06"/>
    <approach name="approach" object="?d" region="?p"/>
    <pour name="pour" object="?d" region="?p"/>
    <retract name="retract" object="?d" region="?p"/>
    <place name="place" robot="?r" object="?d" region="?p" placements="16" lift="0.06"/>
  </actions>
</tamp>
