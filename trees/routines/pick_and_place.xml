<?xml version="1.0" encoding="UTF-8"?>
<!-- Assisted routine "pick and place" (the paper's block and ball tasks): the user points at the
     object (3 s dwell), the arm picks it from above; then the user points at where it goes
     (a container, a glass), the arm carries it there and lets go above it.
     Inputs (SubTree attributes):
       grasp_offset  tool tip relative to the pointed surface point when grasping
                     [m, base_link], e.g. "0;0;-0.025" (2.5 cm down the object's side)
       place_offset  tool tip relative to the pointed place when letting go [m, base_link],
                     e.g. "0;0;0.08" (8 cm above the container's floor or the glass's rim)
       effort        grip effort, 0..1
     Fails (and says so) when the jaws close on nothing. -->
<root BTCPP_format="4" main_tree_to_execute="PickAndPlace">
  <BehaviorTree ID="PickAndPlace">
    <Sequence>
      <UserFeedback beep="confirm" say="point at what I should pick" />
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
      <Grip name="pick" action="close" effort="{effort}" />
      <Fallback>
        <GripperHolding />
        <ForceFailure>
          <UserFeedback beep="error" say="I could not grasp it" />
        </ForceFailure>
      </Fallback>
      <PlanAndGo name="lift" target="{object}" orientation="current" offset="0;0;0.12" />
      <UserFeedback beep="confirm" say="point at where it goes" />
      <RetryUntilSuccessful num_attempts="-1">
        <Sequence>
          <SpotInRegion />
          <SpotStable radius="0.04" duration="3.0" point="{place}" />
        </Sequence>
      </RetryUntilSuccessful>
      <PlanAndGo name="to_place" target="{place}" orientation="current" offset="{place_offset}" />
      <Grip name="place" action="open" />
      <PlanAndGo name="retreat" target="{place}" orientation="current" offset="0;0;0.15" />
    </Sequence>
  </BehaviorTree>
</root>
