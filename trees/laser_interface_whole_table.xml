<?xml version="1.0" encoding="UTF-8"?>
<!-- A caregiver's variant of trees/laser_interface.xml: targets anywhere on the table, not only
     in the reference workspace. The keyboard mode is the shipped one (included); the
     environment mode is redefined with the whole table top as its region and a spoken warning
     when the arm cannot go there (the far corners are out of its reach). The paper keyboard
     still wins: keyboard mode is tried first, so a spot on the keyboard is never a target.
     Check it: `laserbt validate trees/laser_interface_whole_table.xml`; its scenario:
     trees/scenarios/unreachable.xml. -->
<root BTCPP_format="4" main_tree_to_execute="WholeTableInterface">
  <include path="laser_interface.xml" />

  <BehaviorTree ID="WholeTableInterface">
    <Repeat num_cycles="-1">
      <ForceSuccess>
        <ReactiveFallback>
          <SubTree ID="KeyboardMode" />
          <SubTree ID="WholeTableEnvironmentMode" />
        </ReactiveFallback>
      </ForceSuccess>
    </Repeat>
  </BehaviorTree>

  <BehaviorTree ID="WholeTableEnvironmentMode">
    <Sequence>
      <SpotInRegion min="0.0;-0.6;-0.02" max="0.8;0.6;0.4" />
      <SpotStable radius="0.04" duration="3.0" point="{target}" />
      <Fallback>
        <PlanAndGo name="go_to_target" target="{target}" orientation="top" offset="0;0;0.02" />
        <ForceFailure>
          <UserFeedback name="say_unreachable" beep="error" say="I cannot reach that" />
        </ForceFailure>
      </Fallback>
    </Sequence>
  </BehaviorTree>
</root>
