<?xml version="1.0"?>
<!-- Built-in nodes only: keeps the daemon ticking while the scripted user points around. -->
<root BTCPP_format="4" main_tree_to_execute="Idle">
  <BehaviorTree ID="Idle">
    <KeepRunningUntilFailure>
      <Sleep msec="100"/>
    </KeepRunningUntilFailure>
  </BehaviorTree>
</root>
