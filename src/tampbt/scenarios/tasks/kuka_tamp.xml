<?xml version="1.0"?>
<!-- Interfacing layer of the tray task in the `kuka-gripper` scene. -->
<tamp name="kuka-trays" seed="0">
  <files domain="robots_domain.pddl" problem="kuka_problem.pddl" scene="kuka-gripper"/>
  <objects>
    <robot pddl="iiwa" scene="iiwa"/>
    <object pddl="box_orange" scene="box_orange"/>
    <object pddl="box_purple" scene="box_purple"/>
    <region pddl="table" scene="table_area"/>
    <region pddl="tray_left" scene="tray_left"/>
    <region pddl="tray_right" scene="tray_right"/>
  </objects>
  <predicates>
    <predicate name="in" test="object-in-region"/>
    <predicate name="holding" test="holding"/>
    <predicate name="hand-empty" test="hand-empty"/>
  </predicates>
  <actions>
    <pick name="pick" robot="?r" object="?i" region="?a" approach="0.08" lift="0.08"/>
    <place name="place" robot="?r" object="?i" region="?a" placements="16" lift="0.08"/>
  </actions>
</tamp>
