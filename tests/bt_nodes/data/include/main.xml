<?xml version="1.0" encoding="UTF-8"?>
<!-- include_test: includes a file in a sub-folder, which includes its neighbour. -->
<root BTCPP_format="4" main_tree_to_execute="Main">
  <include path="sub/common.xml"/>
  <BehaviorTree ID="Main">
    <Sequence>
      <SubTree ID="Common" _autoremap="true"/>
      <Script code="trace := trace .. ',main'"/>
    </Sequence>
  </BehaviorTree>
</root>
