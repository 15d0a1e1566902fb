<?xml version="1.0" encoding="UTF-8"?>
<root BTCPP_format="4" main_tree_to_execute="MainTree">
  <BehaviorTree ID="MainTree">
    <Sequence name="seq">
      <Script name="tick" code="t += 1"/>
      <Script name="write_x" code="x := t" _skipIf="t == 2"/>
      <Script name="write_x_again" code="x := t * 10" _skipIf="t != 3"/>
      <ForceSuccess name="fx">
        <WasEntryUpdated name="x_updated" entry="{x}"/>
      </ForceSuccess>
      <ForceSuccess name="fy">
        <WasEntryUpdated name="y_updated" entry="{y}"/>
      </ForceSuccess>
      <ForceSuccess name="fz">
        <WasEntryUpdated name="z_updated" entry="z"/>
      </ForceSuccess>
      <ForceSuccess name="fw">
        <WasEntryUpdated name="w_updated" entry="w"/>
      </ForceSuccess>
    </Sequence>
  </BehaviorTree>
</root>
