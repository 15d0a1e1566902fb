<?xml version="1.0" encoding="UTF-8"?>
<root BTCPP_format="4" main_tree_to_execute="MainTree">
  <BehaviorTree ID="MainTree">
    <LoopString name="loop" queue="{s}" value="{v}">
      <ScriptedSyncAction name="use" id="use" in="{v}"/>
    </LoopString>
  </BehaviorTree>
</root>
