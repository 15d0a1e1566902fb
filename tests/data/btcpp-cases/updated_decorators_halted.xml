<?xml version="1.0" encoding="UTF-8"?>
<root BTCPP_format="4" main_tree_to_execute="MainTree">
  <BehaviorTree ID="MainTree">
    <Parallel name="par" success_count="-1" failure_count="1">
      <WaitValueUpdate name="wait" entry="{x}">
        <ScriptedAction name="a" id="a"/>
      </WaitValueUpdate>
      <SkipUnlessUpdated name="skip" entry="{x}">
        <ScriptedAction name="b" id="b"/>
      </SkipUnlessUpdated>
    </Parallel>
  </BehaviorTree>
</root>
