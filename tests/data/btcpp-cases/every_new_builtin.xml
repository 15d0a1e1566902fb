<?xml version="1.0" encoding="UTF-8"?>
<root BTCPP_format="4" main_tree_to_execute="MainTree">
  <BehaviorTree ID="MainTree">
    <Sequence name="main">
      <Script name="init" code="mode := 2"/>
      <TryCatch name="try" catch_on_halt="true">
        <LoopString name="steps" queue="{plan}" value="{step}">
          <Switch2 name="dispatch" variable="{step}" case_1="move" case_2="grip">
            <ScriptedAction name="move" id="move" in="{step}"/>
            <ScriptedSyncAction name="grip" id="grip" in="{step}"/>
            <ScriptedSyncAction name="unknown" id="unknown" in="{step}"/>
          </Switch2>
        </LoopString>
        <ScriptedSyncAction name="recover" id="recover"/>
      </TryCatch>
      <ForceSuccess name="fs">
        <WasEntryUpdated name="step_changed" entry="{step}"/>
      </ForceSuccess>
      <SkipUnlessUpdated name="if_mode" entry="{mode}">
        <Switch3 name="by_mode" variable="{mode}" case_1="1" case_2="2" case_3="3">
          <ScriptedSyncAction name="m1" id="m1"/>
          <ScriptedSyncAction name="m2" id="m2"/>
          <ScriptedSyncAction name="m3" id="m3"/>
          <ScriptedSyncAction name="m_default" id="m_default"/>
        </Switch3>
      </SkipUnlessUpdated>
      <Switch4 name="s4" variable="d" case_1="a" case_2="b" case_3="c" case_4="d">
        <AlwaysFailure name="s4_a"/>
        <AlwaysFailure name="s4_b"/>
        <AlwaysFailure name="s4_c"/>
        <LoopBool name="flags" queue="true;false" value="{flag}">
          <ScriptedSyncAction name="flag_use" id="flag_use"/>
        </LoopBool>
        <AlwaysFailure name="s4_default"/>
      </Switch4>
      <Switch5 name="s5" variable="e" case_1="a" case_2="b" case_3="c" case_4="d" case_5="e">
        <AlwaysFailure name="s5_a"/>
        <AlwaysFailure name="s5_b"/>
        <AlwaysFailure name="s5_c"/>
        <AlwaysFailure name="s5_d"/>
        <LoopDouble name="gains" queue="0.5;1.5" value="{gain}">
          <ScriptedSyncAction name="gain_use" id="gain_use"/>
        </LoopDouble>
        <AlwaysFailure name="s5_default"/>
      </Switch5>
      <Switch6 name="s6" variable="z" case_1="a" case_2="b" case_3="c" case_4="d" case_5="e" case_6="f">
        <AlwaysFailure name="s6_a"/>
        <AlwaysFailure name="s6_b"/>
        <AlwaysFailure name="s6_c"/>
        <AlwaysFailure name="s6_d"/>
        <AlwaysFailure name="s6_e"/>
        <AlwaysFailure name="s6_f"/>
        <LoopInt name="counts" queue="{counts}" value="{count}">
          <ScriptedSyncAction name="count_use" id="count_use"/>
        </LoopInt>
      </Switch6>
      <WaitValueUpdate name="wait_count" entry="{count}">
        <ScriptedSyncAction name="report" id="report"/>
      </WaitValueUpdate>
    </Sequence>
  </BehaviorTree>
</root>
