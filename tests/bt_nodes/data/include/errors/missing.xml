<?xml version="1.0" encoding="UTF-8"?>
<root BTCPP_format="4">
  <BehaviorTree ID="Main"><AlwaysSuccess/></BehaviorTree>
  <include path="not_there.xml"/>
  <include/>
</root>
