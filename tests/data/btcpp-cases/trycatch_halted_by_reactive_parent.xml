<?xml version="1.0" encoding="UTF-8"?>
<root BTCPP_format="4" main_tree_to_execute="MainTree">
  <BehaviorTree ID="MainTree">
    <ReactiveSequence name="rs">
      <ScriptedCondition name="guard" id="guard"/>
      <TryCatch name="tc" catch_on_halt="true">
        <ScriptedAction name="work" id="work"/>
        <ScriptedSyncAction name="cleanup" id="cleanup"/>
      </TryCatch>
    </ReactiveSequence>
  </BehaviorTree>
</root>
