<?xml version="1.0" encoding="UTF-8"?>
<root BTCPP_format="4" main_tree_to_execute="A">
  <include path="b.xml"/>
  <BehaviorTree ID="A"><SubTree ID="B"/></BehaviorTree>
</root>
