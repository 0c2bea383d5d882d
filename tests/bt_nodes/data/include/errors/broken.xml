<?xml version="1.0" encoding="UTF-8"?>
<root BTCPP_format="4">
  <BehaviorTree ID="Broken">
    <Sleep msec="soon"/>
  </BehaviorTree>
</root>
