<?xml version="1.0"?>
<!-- Interfacing layer of the rooms task: a base-only cart carries two crates from room 2
     to room 1. Pick and place are the built-in kinds: for a robot without an arm they
     drive the base beside the crate and attach it, or drive it to a free spot of the
     region and detach it (docs/robots.md, "A robot without an arm"). -->
<tamp name="rooms" seed="0" max_task_replans="3">
  <files domain="rooms_domain.pddl" problem="rooms_problem.pddl" scene="rooms"/>
  <objects>
    <robot pddl="cart" scene="cart"/>
    <object pddl="crate1" scene="crate_a"/>
    <object pddl="crate2" scene="crate_b"/>
    <region pddl="room1" scene="room1_area" base="at_room1"/>
    <region pddl="room2" scene="room2_area" base="at_room2"/>
  </objects>
  <predicates>
    <predicate name="in" test="object-in-region"/>
    <predicate name="holding" test="holding"/>
    <predicate name="handEmpty" test="hand-empty"/>
    <predicate name="at" test="robot-at-region"/>
  </predicates>
  <actions>
    <move name="move" robot="?r" from="?from" to="?to"/>
    <pick name="pick" robot="?r" object="?c" region="?m"/>
    <place name="place" robot="?r" object="?c" region="?m" placements="12"/>
  </actions>
</tamp>
