<?xml version="1.0" encoding="UTF-8"?>
<!-- Assisted routine "hold for cutting" (the paper's bread task): the user points at the object,
     the arm reaches it from above, grasps it and holds it still while the user cuts with the
     healthy arm, until the user presses the release button; then it lets go and backs off.
     Inputs (SubTree attributes):
       release_button  button that ends the hold (1 s dwell)
       grasp_offset    where the tool tip goes relative to the pointed surface point
                       [m, base_link], e.g. "0;0;-0.03": 3 cm down so the jaws close on the
                       object's top
       effort          grip effort, 0..1 of the gripper's maximum
     Fails (and says so) when the jaws close on nothing. -->
<root BTCPP_format="4" main_tree_to_execute="HoldForCutting">
  <BehaviorTree ID="HoldForCutting">
    <Sequence>
      <UserFeedback beep="confirm" say="point at what I should hold" />
      <RetryUntilSuccessful num_attempts="-1">
        <Sequence>
          <SpotInRegion />
          <SpotStable radius="0.04" duration="3.0" point="{object}" />
        </Sequence>
      </RetryUntilSuccessful>
      <Grip action="open" />
      <PlanAndGo name="above_object" target="{object}" orientation="top" offset="0;0;0.05" />
      <PlanAndGo name="down_to_grasp" target="{object}" orientation="top" offset="{grasp_offset}"
                 speed_scale="0.5" />
      <Grip name="grasp" action="close" effort="{effort}" />
      <Fallback>
        <GripperHolding />
        <ForceFailure>
          <UserFeedback beep="error" say="I could not grasp it" />
        </ForceFailure>
      </Fallback>
      <UserFeedback beep="confirm" say="holding; look at release when done" />
      <RetryUntilSuccessful name="wait_for_release" num_attempts="-1">
        <SpotInButton button="{release_button}" dwell="1.0" />
      </RetryUntilSuccessful>
      <Grip name="let_go" action="open" />
      <PlanAndGo name="back_off" target="{object}" orientation="top" offset="0;0;0.08" />
    </Sequence>
  </BehaviorTree>
</root>
