<?xml version="1.0" encoding="UTF-8"?>
<root BTCPP_format="4"
      main_tree_to_execute="MainTree">
  <TreeNodesModel>
    <Action ID="Unused">
      <input_port name="id">the
script id</input_port>
      <description><![CDATA[one
two]]></description>
    </Action>
  </TreeNodesModel>
  <BehaviorTree ID="MainTree">
    <Sequence name="s">
      <Script name="multi" code="a := 1;&#10;b := 2"/>
      <Script name="multi2" code="c := 1;
d := 2"/>
      <AlwaysSuccess
          name="spread"/>
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<Inverter name="i">
<AlwaysSuccess name="leaf"/>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
    </Sequence>
  </BehaviorTree>
</root>
