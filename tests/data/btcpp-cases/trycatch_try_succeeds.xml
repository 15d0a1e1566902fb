<?xml version="1.0" encoding="UTF-8"?>
<root BTCPP_format="4" main_tree_to_execute="MainTree">
  <BehaviorTree ID="MainTree">
    <TryCatch name="tc">
      <ScriptedAction name="a" id="a"/>
      <ScriptedSyncAction name="b" id="b"/>
      <ScriptedAction name="c" id="c"/>
    </TryCatch>
  </BehaviorTree>
</root>
