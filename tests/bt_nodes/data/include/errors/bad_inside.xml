<?xml version="1.0" encoding="UTF-8"?>
<root BTCPP_format="4" main_tree_to_execute="Main">
  <include path="broken.xml"/>
  <BehaviorTree ID="Main"><SubTree ID="Broken"/></BehaviorTree>
</root>
