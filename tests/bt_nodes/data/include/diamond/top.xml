<?xml version="1.0" encoding="UTF-8"?>
<!-- left.xml and right.xml both include base.xml: it is read once. -->
<root BTCPP_format="4" main_tree_to_execute="Top">
  <include path="left.xml"/>
  <include path="right.xml"/>
  <BehaviorTree ID="Top">
    <Sequence>
      <SubTree ID="Left" _autoremap="true"/>
      <SubTree ID="Right" _autoremap="true"/>
    </Sequence>
  </BehaviorTree>
</root>
