<?xml version="1.0" encoding="UTF-8"?>
<!-- Fixture of xml_loader_test: two script steps around a 10 ms sleep. -->
<root BTCPP_format="4" main_tree_to_execute="TwoStep">
  <BehaviorTree ID="TwoStep">
    <Sequence>
      <Script code="steps := 1"/>
      <Sleep msec="10"/>
      <Script code="steps += 1"/>
    </Sequence>
  </BehaviorTree>
</root>
