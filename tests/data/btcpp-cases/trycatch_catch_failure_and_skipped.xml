<?xml version="1.0" encoding="UTF-8"?>
<root BTCPP_format="4" main_tree_to_execute="MainTree">
  <BehaviorTree ID="MainTree">
    <Sequence name="seq">
      <ForceSuccess name="fs">
        <TryCatch name="tc1">
          <AlwaysSuccess name="skip_me" _skipIf="true"/>
          <ScriptedSyncAction name="fail" id="fail"/>
          <ScriptedSyncAction name="catch1" id="catch1"/>
        </TryCatch>
      </ForceSuccess>
      <TryCatch name="tc2">
        <AlwaysSuccess name="s1" _skipIf="true"/>
        <AlwaysSuccess name="s2" _skipIf="true"/>
        <ScriptedSyncAction name="catch2" id="catch2"/>
      </TryCatch>
      <ScriptedSyncAction name="after" id="after"/>
    </Sequence>
  </BehaviorTree>
</root>
