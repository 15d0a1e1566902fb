<?xml version="1.0" encoding="UTF-8"?>
<root BTCPP_format="4" main_tree_to_execute="MainTree">
  <BehaviorTree ID="MainTree">
    <TryCatch name="tc" catch_on_halt="true">
      <ScriptedSyncAction name="a" id="a"/>
      <ScriptedAction name="c" id="c"/>
    </TryCatch>
  </BehaviorTree>
</root>
