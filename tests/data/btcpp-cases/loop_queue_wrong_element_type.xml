<?xml version="1.0" encoding="UTF-8"?>
<root BTCPP_format="4" main_tree_to_execute="MainTree">
  <BehaviorTree ID="MainTree">
    <LoopInt name="loop" queue="{q}" value="{v}">
      <ScriptedSyncAction name="use" id="use"/>
    </LoopInt>
  </BehaviorTree>
</root>
