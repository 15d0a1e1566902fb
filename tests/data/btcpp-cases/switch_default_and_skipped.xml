<?xml version="1.0" encoding="UTF-8"?>
<root BTCPP_format="4" main_tree_to_execute="MainTree">
  <BehaviorTree ID="MainTree">
    <Sequence name="seq">
      <Switch2 name="no_variable" case_1="a" case_2="b">
        <ScriptedSyncAction name="nv_1" id="nv_1"/>
        <ScriptedSyncAction name="nv_2" id="nv_2"/>
        <ScriptedSyncAction name="nv_default" id="nv_default"/>
      </Switch2>
      <Switch2 name="empty_variable" variable="{unset}" case_1="a" case_2="b">
        <ScriptedSyncAction name="ev_1" id="ev_1"/>
        <ScriptedSyncAction name="ev_2" id="ev_2"/>
        <ScriptedSyncAction name="ev_default" id="ev_default"/>
      </Switch2>
      <Switch2 name="missing_case" variable="b" case_2="b">
        <ScriptedSyncAction name="mc_1" id="mc_1"/>
        <ScriptedSyncAction name="mc_2" id="mc_2"/>
        <ScriptedSyncAction name="mc_default" id="mc_default"/>
      </Switch2>
      <Switch2 name="skipped" variable="a" case_1="a" case_2="b">
        <ScriptedSyncAction name="sk_1" id="sk_1" _skipIf="true"/>
        <ScriptedSyncAction name="sk_2" id="sk_2"/>
        <ScriptedSyncAction name="sk_default" id="sk_default"/>
      </Switch2>
      <ScriptedSyncAction name="after" id="after"/>
    </Sequence>
  </BehaviorTree>
</root>
