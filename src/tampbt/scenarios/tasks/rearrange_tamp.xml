<?xml version="1.0"?>
<!-- Interfacing layer of the table rearrangement in the `panda-table` scene. -->
<tamp name="rearrange" seed="0">
  <files domain="rearrange_domain.pddl" problem="rearrange_problem.pddl" scene="panda-table"/>
  <objects>
    <robot pddl="panda" scene="panda"/>
    <object pddl="cube_red" scene="cube_red"/>
    <object pddl="cube_blue" scene="cube_blue"/>
    <object pddl="can_green" scene="can_green"/>
    <region pddl="table" scene="table_area"/>
    <region pddl="shelf_left" scene="shelf_left_top"/>
    <region pddl="shelf_right" scene="shelf_right_top"/>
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
