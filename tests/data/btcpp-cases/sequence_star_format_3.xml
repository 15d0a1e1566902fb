<?xml version="1.0" encoding="UTF-8"?>
<root BTCPP_format="3" main_tree_to_execute="MainTree">
  <BehaviorTree ID="MainTree">
    <SequenceStar name="seq">
      <AlwaysSuccess name="a"/>
    </SequenceStar>
  </BehaviorTree>
</root>
