<?xml version="1.0" encoding="UTF-8"?>
<root BTCPP_format="4" main_tree_to_execute="MainTree">
  <BehaviorTree ID="MainTree">
    <Sequence name="seq">
      <Switch2 name="sw" variable="{v}" case_1="a" case_2="b">
        <ScriptedAction name="a" id="a"/>
        <ScriptedAction name="b" id="b"/>
        <ScriptedAction name="d" id="d"/>
      </Switch2>
    </Sequence>
  </BehaviorTree>
</root>
