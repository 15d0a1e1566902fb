<?xml version="1.0" encoding="UTF-8"?>
<root BTCPP_format="4" main_tree_to_execute="MainTree">
  <BehaviorTree ID="MainTree">
    <ReactiveSequence name="rs">
      <Script name="inc" code="c += 1; k := c"/>
      <Switch3 name="sw" variable="{k}" case_1="1" case_2="2" case_3="3">
        <ScriptedAction name="one" id="one"/>
        <ScriptedAction name="two" id="two"/>
        <ScriptedAction name="three" id="three"/>
        <ScriptedAction name="other" id="other"/>
      </Switch3>
    </ReactiveSequence>
  </BehaviorTree>
</root>
