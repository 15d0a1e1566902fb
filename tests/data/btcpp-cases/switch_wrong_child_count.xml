<?xml version="1.0" encoding="UTF-8"?>
<root BTCPP_format="4" main_tree_to_execute="MainTree">
  <BehaviorTree ID="MainTree">
    <Switch2 name="sw" variable="a" case_1="a" case_2="b">
      <ScriptedSyncAction name="x" id="x"/>
      <ScriptedSyncAction name="y" id="y"/>
    </Switch2>
  </BehaviorTree>
</root>
