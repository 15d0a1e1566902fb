<?xml version="1.0"?>
<!-- Interfacing layer of the three-block tower in the `tower-table` scene: stack and
     unstack are places and picks on the regions that sit on top of the blocks; `clear`
     is perceived (nothing in a region on the block), `top-of` is static bookkeeping. -->
<tamp name="tower" seed="0">
  <files domain="tower_domain.pddl" problem="tower_problem.pddl" scene="tower-table"/>
  <objects>
    <robot pddl="panda" scene="panda"/>
    <object pddl="block_a" scene="block_a"/>
    <object pddl="block_b" scene="block_b"/>
    <object pddl="block_c" scene="block_c"/>
    <region pddl="table" scene="table_area"/>
    <region pddl="tower_base" scene="tower_base"/>
    <region pddl="on_block_a" scene="on_block_a"/>
    <region pddl="on_block_b" scene="on_block_b"/>
    <region pddl="on_block_c" scene="on_block_c"/>
  </objects>
  <predicates>
    <predicate name="on" test="object-in-region"/>
    <predicate name="holding" test="holding"/>
    <predicate name="hand-empty" test="hand-empty"/>
    <predicate name="clear" test="object-clear"/>
  </predicates>
  <actions>
    <pick name="pick" robot="?r" object="?b" region="?s" approach="0.08" lift="0.08"/>
    <place name="place" robot="?r" object="?b" region="?s" placements="16" lift="0.08"/>
    <pick name="unstack" robot="?r" object="?b" region="?t" approach="0.08" lift="0.08"/>
    <place name="stack" robot="?r" object="?b" region="?t" placements="4" lift="0.08"/>
  </actions>
</tamp>
