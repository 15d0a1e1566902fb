<?xml version="1.0" encoding="UTF-8"?>
<root BTCPP_format="4" main_tree_to_execute="MainTree">
  <BehaviorTree ID="MainTree">
    <Sequence name="seq">
      <LoopInt name="skip_empty" queue="{q}" if_empty="SKIPPED">
        <ScriptedSyncAction name="a" id="a"/>
      </LoopInt>
      <LoopDouble name="success_empty" queue="{qd}" if_empty="SUCCESS">
        <ScriptedSyncAction name="b" id="b"/>
      </LoopDouble>
      <LoopString name="literal_empty" queue="">
        <ScriptedSyncAction name="c" id="c"/>
      </LoopString>
      <Inverter name="inv">
        <LoopBool name="failure_empty" queue="{qb}" if_empty="FAILURE">
          <ScriptedSyncAction name="d" id="d"/>
        </LoopBool>
      </Inverter>
    </Sequence>
  </BehaviorTree>
</root>
