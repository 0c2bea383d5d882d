<?xml version="1.0" encoding="UTF-8"?>
<!-- A routine's logic tried without a robot: `laserbt exec trees/examples/routine_dry_run.xml`.
     "Grasp" is retried up to three times, each try limited to 2 s; the hold lasts `hold_ms`.
     Built-in nodes only: the attempts are simulated with scripts and sleeps. -->
<root BTCPP_format="4" main_tree_to_execute="HoldForCutting">
  <BehaviorTree ID="HoldForCutting">
    <Sequence>
      <Script code="attempts := 0; held := false" />
      <RetryUntilSuccessful num_attempts="3">
        <SubTree ID="TryGrasp" attempts="{attempts}" />
      </RetryUntilSuccessful>
      <Sleep msec="{hold_ms}" _onSuccess="held := true" />
    </Sequence>
  </BehaviorTree>

  <BehaviorTree ID="TryGrasp">
    <Timeout msec="2000">
      <Sequence>
        <Script code="attempts += 1" />
        <Sleep msec="500" />
        <!-- In this dry run the second attempt is the one that closes on the object. -->
        <ScriptCondition code="attempts >= 2" />
      </Sequence>
    </Timeout>
  </BehaviorTree>
</root>
