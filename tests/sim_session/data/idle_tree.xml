<?xml version="1.0"?>
<!-- Built-in nodes only: keeps the tree running so the session's loops all turn. -->
<root BTCPP_format="4" main_tree_to_execute="Idle">
  <BehaviorTree ID="Idle">
    <KeepRunningUntilFailure>
      <Sleep msec="100"/>
    </KeepRunningUntilFailure>
  </BehaviorTree>
</root>
