<?xml version="1.0" encoding="UTF-8"?>
<root BTCPP_format="4" main_tree_to_execute="MainTree">
  <BehaviorTree ID="MainTree">
    <Sequence name="seq">
      <LoopDouble name="doubles" queue="1.5;2;-3e1;4x" value="{d}">
        <ScriptedSyncAction name="d_use" id="d_use"/>
      </LoopDouble>
      <LoopBool name="bools" queue="true;0;False" value="{b}">
        <ScriptedSyncAction name="b_use" id="b_use"/>
      </LoopBool>
      <LoopString name="strings" queue="a; b;;c" value="{s}">
        <ScriptedSyncAction name="s_use" id="s_use" in="{s}"/>
      </LoopString>
      <LoopInt name="ints" queue="-7;2x;0" value="{i}">
        <ScriptedSyncAction name="i_use" id="i_use"/>
      </LoopInt>
    </Sequence>
  </BehaviorTree>
</root>
