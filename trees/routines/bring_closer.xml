<?xml version="1.0" encoding="UTF-8"?>
<!-- Assisted routine "bring closer": moves what the gripper holds to a pose near the user,
     keeping the tool's orientation (a held bottle stays upright). Says so and fails when the
     gripper holds nothing.
     Inputs (SubTree attributes):
       pose          where the tool goes [m, base_link], e.g. "0.7;0;0.25" (in front of the
                     user's chest at the reference seat)
       speed_scale   fraction of the nominal speeds, (0, 1] -->
<root BTCPP_format="4" main_tree_to_execute="BringCloser">
  <BehaviorTree ID="BringCloser">
    <Fallback>
      <Sequence>
        <GripperHolding />
        <PlanAndGo name="to_user" target="{pose}" orientation="current"
                   speed_scale="{speed_scale}" />
      </Sequence>
      <ForceFailure>
        <UserFeedback beep="warning" say="I am not holding anything" />
      </ForceFailure>
    </Fallback>
  </BehaviorTree>
</root>
