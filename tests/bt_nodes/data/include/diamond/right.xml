<?xml version="1.0" encoding="UTF-8"?>
<root BTCPP_format="4">
  <include path="base.xml"/>
  <BehaviorTree ID="Right"><SubTree ID="Base" _autoremap="true"/></BehaviorTree>
</root>
