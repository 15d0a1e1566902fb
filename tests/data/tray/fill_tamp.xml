<?xml version="1.0"?>
<!-- Three cubes onto the tray, with the documented defaults (no placements attribute).
     Fixture of tests/test_tamp_placements.py. -->
<tamp name="fill-tray" seed="0">
  <files domain="domain.pddl" problem="fill_problem.pddl" scene="fill_scene.xml"/>
  <objects>
    <robot pddl="panda" scene="panda"/>
    <object pddl="cube_a"/>
    <object pddl="cube_b"/>
    <object pddl="cube_c"/>
    <region pddl="table" scene="table_area"/>
    <region pddl="tray" scene="tray_area"/>
  </objects>
  <predicates>
    <predicate name="in" test="object-in-region"/>
    <predicate name="holding" test="holding"/>
    <predicate name="hand-empty" test="hand-empty"/>
  </predicates>
  <actions>
    <pick name="pick" robot="?r" object="?i" region="?a" grasps="top"/>
    <place name="place" robot="?r" object="?i" region="?a"/>
  </actions>
</tamp>
