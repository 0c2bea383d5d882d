<?xml version="1.0" encoding="UTF-8"?>
<root BTCPP_format="4">
  <BehaviorTree ID="Base"><Script code="visits := visits + 1"/></BehaviorTree>
</root>
