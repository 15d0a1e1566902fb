<?xml version="1.0" encoding="UTF-8"?>
<root BTCPP_format="4" main_tree_to_execute="MainTree">
  <BehaviorTree ID="MainTree">
    <Sequence name="seq">
      <Script name="tick" code="t += 1"/>
      <Script name="write_x" code="x := t" _skipIf="t == 2 || t == 4"/>
      <SkipUnlessUpdated name="skip" entry="{x}">
        <ScriptedAction name="work" id="work" in="{x}"/>
      </SkipUnlessUpdated>
      <ScriptedSyncAction name="after" id="after"/>
    </Sequence>
  </BehaviorTree>
</root>
