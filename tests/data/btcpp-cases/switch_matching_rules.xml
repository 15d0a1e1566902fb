<?xml version="1.0" encoding="UTF-8"?>
<root BTCPP_format="4" main_tree_to_execute="MainTree">
  <BehaviorTree ID="MainTree">
    <Sequence name="seq">
      <Script name="set" code="d := 2.0; one := 1"/>
      <Switch2 name="real" variable="{d}" case_1="3" case_2="2">
        <ScriptedSyncAction name="real_1" id="real_1"/>
        <ScriptedSyncAction name="real_2" id="real_2"/>
        <ScriptedSyncAction name="real_default" id="real_default"/>
      </Switch2>
      <Switch2 name="prefix" variable="1.5" case_1="1" case_2="1.50">
        <ScriptedSyncAction name="prefix_1" id="prefix_1"/>
        <ScriptedSyncAction name="prefix_2" id="prefix_2"/>
        <ScriptedSyncAction name="prefix_default" id="prefix_default"/>
      </Switch2>
      <Switch4 name="zeros" variable="007" case_1="x" case_2="7.5" case_3="7" case_4="07">
        <ScriptedSyncAction name="zeros_1" id="zeros_1"/>
        <ScriptedSyncAction name="zeros_2" id="zeros_2"/>
        <ScriptedSyncAction name="zeros_3" id="zeros_3"/>
        <ScriptedSyncAction name="zeros_4" id="zeros_4"/>
        <ScriptedSyncAction name="zeros_default" id="zeros_default"/>
      </Switch4>
      <Switch5 name="enum" variable="RED" case_1="0" case_2="{c}" case_3="1" case_4="RED" case_5="2">
        <ScriptedSyncAction name="enum_1" id="enum_1"/>
        <ScriptedSyncAction name="enum_2" id="enum_2"/>
        <ScriptedSyncAction name="enum_3" id="enum_3"/>
        <ScriptedSyncAction name="enum_4" id="enum_4"/>
        <ScriptedSyncAction name="enum_5" id="enum_5"/>
        <ScriptedSyncAction name="enum_default" id="enum_default"/>
      </Switch5>
      <Switch6 name="text" variable="{s}" case_1="Go" case_2="go " case_3="+1" case_4="1e0" case_5="0x1" case_6="go">
        <ScriptedSyncAction name="text_1" id="text_1"/>
        <ScriptedSyncAction name="text_2" id="text_2"/>
        <ScriptedSyncAction name="text_3" id="text_3"/>
        <ScriptedSyncAction name="text_4" id="text_4"/>
        <ScriptedSyncAction name="text_5" id="text_5"/>
        <ScriptedSyncAction name="text_6" id="text_6"/>
        <ScriptedSyncAction name="text_default" id="text_default"/>
      </Switch6>
      <Switch2 name="one" variable="{one}" case_1="+1" case_2="1">
        <ScriptedSyncAction name="one_1" id="one_1"/>
        <ScriptedSyncAction name="one_2" id="one_2"/>
        <ScriptedSyncAction name="one_default" id="one_default"/>
      </Switch2>
    </Sequence>
  </BehaviorTree>
</root>
