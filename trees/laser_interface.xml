<?xml version="1.0" encoding="UTF-8"?>
<!-- The paper's laser interface (Torielli et al., RA-L 2024) as one tree: both modes, switched
     only by where the spot is.
       keyboard mode     the spot rests on the paper keyboard (trees/keyboards/paper_keyboard.xml):
                         a 1 s dwell on a button presses it; the six jog buttons move the tool
                         at 0.025 m/s in the base frame and the two yaw buttons turn it at
                         0.25 rad/s about its own axis for as long as the spot stays on the
                         button (hold): the spot leaving the button stops the jog at once;
                         open/close act once per dwell (step).
       environment mode  the spot rests anywhere else in the workspace: 3 s within 0.04 m selects
                         the point, and the arm moves there on a collision-free path with the
                         gripper pointing down (top grasp), stopping 2 cm above the surface.
     The tree never ends: after each action it starts over (Repeat -1), so a new dwell is needed
     for the next one. Check it: `laserbt validate trees/laser_interface.xml`. -->
<root BTCPP_format="4" main_tree_to_execute="LaserInterface">
  <BehaviorTree ID="LaserInterface">
    <Repeat num_cycles="-1">
      <ForceSuccess>
        <ReactiveFallback>
          <SubTree ID="KeyboardMode" />
          <SubTree ID="EnvironmentMode" />
        </ReactiveFallback>
      </ForceSuccess>
    </Repeat>
  </BehaviorTree>

  <!-- Re-checked every tick: the spot leaving the keyboard halts whatever button runs. -->
  <BehaviorTree ID="KeyboardMode">
    <ReactiveSequence>
      <SpotOnKeyboard />
      <SubTree ID="PaperButtons" />
    </ReactiveSequence>
  </BehaviorTree>

  <!-- The paper's ten buttons. A button waiting for its dwell fails, so the fallback moves on
       to the next one; the first whose dwell completed runs. -->
  <BehaviorTree ID="PaperButtons">
    <ReactiveFallback>
      <OnButton name="x_plus" button="x_plus" mode="hold" dwell="1.0">
        <TwistJog linear="0.025;0;0" frame="base" />
      </OnButton>
      <OnButton name="x_minus" button="x_minus" mode="hold" dwell="1.0">
        <TwistJog linear="-0.025;0;0" frame="base" />
      </OnButton>
      <OnButton name="y_plus" button="y_plus" mode="hold" dwell="1.0">
        <TwistJog linear="0;0.025;0" frame="base" />
      </OnButton>
      <OnButton name="y_minus" button="y_minus" mode="hold" dwell="1.0">
        <TwistJog linear="0;-0.025;0" frame="base" />
      </OnButton>
      <OnButton name="z_plus" button="z_plus" mode="hold" dwell="1.0">
        <TwistJog linear="0;0;0.025" frame="base" />
      </OnButton>
      <OnButton name="z_minus" button="z_minus" mode="hold" dwell="1.0">
        <TwistJog linear="0;0;-0.025" frame="base" />
      </OnButton>
      <OnButton name="yaw_plus" button="yaw_plus" mode="hold" dwell="1.0">
        <Yaw rate="0.25" />
      </OnButton>
      <OnButton name="yaw_minus" button="yaw_minus" mode="hold" dwell="1.0">
        <Yaw rate="-0.25" />
      </OnButton>
      <OnButton name="open_gripper" button="open_gripper" mode="step" dwell="1.0">
        <Grip action="open" />
      </OnButton>
      <OnButton name="close_gripper" button="close_gripper" mode="step" dwell="1.0">
        <Grip action="close" effort="0.5" />
      </OnButton>
    </ReactiveFallback>
  </BehaviorTree>

  <!-- Not reactive on purpose: once a target is chosen the arm goes there even if the user
       looks elsewhere (a keyboard button pressed meanwhile pre-empts it). -->
  <BehaviorTree ID="EnvironmentMode">
    <Sequence>
      <SpotInRegion min="0.15;-0.35;-0.02" max="0.75;0.35;0.4" />
      <SpotStable radius="0.04" duration="3.0" point="{target}" />
      <PlanAndGo name="go_to_target" target="{target}" orientation="top" offset="0;0;0.02" />
    </Sequence>
  </BehaviorTree>
</root>
