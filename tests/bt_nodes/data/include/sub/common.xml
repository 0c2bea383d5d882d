<?xml version="1.0" encoding="UTF-8"?>
<!-- Included by ../main.xml; its own include is relative to this folder. -->
<root BTCPP_format="4">
  <include path="leaf.xml"/>
  <BehaviorTree ID="Common">
    <Sequence>
      <SubTree ID="Leaf" _autoremap="true"/>
      <Script code="trace := trace .. ',common'"/>
    </Sequence>
  </BehaviorTree>
</root>
