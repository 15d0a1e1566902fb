<?xml version="1.0" encoding="UTF-8"?>
<root BTCPP_format="4" main_tree_to_execute="MainTree">
  <BehaviorTree ID="MainTree">
    <ReactiveSequence name="rs">
      <Script name="tick" code="t += 1"/>
      <Script name="write_x" code="x := t" _skipIf="t &lt; 3"/>
      <WaitValueUpdate name="wait" entry="{x}">
        <ScriptedSyncAction name="work" id="work" in="{x}"/>
      </WaitValueUpdate>
    </ReactiveSequence>
  </BehaviorTree>
</root>
