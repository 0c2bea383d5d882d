<?xml version="1.0"?>
<!-- The tree the example daemon configs start with: waits (a placeholder until the laser
     interface trees land). Replace it with POST /tree or by editing this file (hot reload). -->
<root BTCPP_format="4" main_tree_to_execute="Idle">
  <BehaviorTree ID="Idle">
    <KeepRunningUntilFailure>
      <Sleep msec="1000"/>
    </KeepRunningUntilFailure>
  </BehaviorTree>
</root>
