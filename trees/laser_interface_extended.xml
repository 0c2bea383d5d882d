<?xml version="1.0" encoding="UTF-8"?>
<!-- The paper's interface as a caregiver extends it, for the caregiver keyboard
     (trees/keyboards/caregiver_keyboard.xml, world trees/worlds/caregiver_world.xml).
     Everything of trees/laser_interface.xml (its ten buttons and environment mode, included
     and reused as they are), plus:
       stop          (step)   stops the arm and whatever routine runs
       go_home       (step)   back to the home pose
       slow_mode     (toggle) one dwell slows every motion and jog to 40 %, the next restores
       step_down     (step)   one dwell, one 1 cm move down
       pitch_plus/minus (hold) tilt the gripper about its own y axis at 0.25 rad/s
       hold          (step)   routine: hold the pointed object for cutting until "release"
       unscrew       (step)   routine: unscrew a grasped cap by one turn, "stop" stops it
       bring_closer  (step)   routine: bring the held object near the user
       pick_place    (step)   routine: pick the pointed object, place it where pointed next
     Routines are started from the keyboard but then run wherever the spot goes (they ask the
     user to point); a keyboard jog or mode button only acts while the spot is on the keyboard. -->
<root BTCPP_format="4" main_tree_to_execute="LaserInterfaceExtended">
  <include path="laser_interface.xml" />
  <include path="routines/hold_for_cutting.xml" />
  <include path="routines/unscrew_cap.xml" />
  <include path="routines/bring_closer.xml" />
  <include path="routines/pick_and_place.xml" />

  <BehaviorTree ID="LaserInterfaceExtended">
    <!-- Two loops side by side: the slow-mode toggle, and the interface itself. -->
    <Parallel success_count="-1" failure_count="1">
      <SubTree ID="SlowModeToggle" />
      <Repeat num_cycles="-1">
        <ForceSuccess>
          <ReactiveFallback>
            <SubTree ID="Routines" />
            <SubTree ID="ExtendedKeyboardMode" />
            <SubTree ID="EnvironmentMode" />
          </ReactiveFallback>
        </ForceSuccess>
      </Repeat>
    </Parallel>
  </BehaviorTree>

  <!-- Toggle: the first dwell sets 40 % speed and keeps the child running; the second dwell
       halts it (SUCCESS), and the speed goes back to 100 %. -->
  <BehaviorTree ID="SlowModeToggle">
    <Repeat num_cycles="-1">
      <ForceSuccess>
        <Sequence>
          <OnButton name="slow_mode" button="slow_mode" mode="toggle" dwell="1.0">
            <Sequence>
              <SetSpeedScale scale="0.4" />
              <UserFeedback beep="info" say="slow" />
              <KeepRunningUntilFailure>
                <AlwaysSuccess />
              </KeepRunningUntilFailure>
            </Sequence>
          </OnButton>
          <SetSpeedScale name="normal_speed" scale="1.0" />
          <UserFeedback beep="info" say="normal speed" />
        </Sequence>
      </ForceSuccess>
    </Repeat>
  </BehaviorTree>

  <!-- Started by one dwell, then run to the end wherever the spot goes. "stop" comes first, so
       it pre-empts any routine that runs. -->
  <BehaviorTree ID="Routines">
    <ReactiveFallback>
      <OnButton name="stop" button="stop" mode="step" dwell="1.0">
        <StopArm />
      </OnButton>
      <OnButton name="go_home" button="go_home" mode="step" dwell="1.0">
        <GoToPose pose="home" />
      </OnButton>
      <OnButton name="hold" button="hold" mode="step" dwell="1.0">
        <SubTree ID="HoldForCutting" release_button="release" grasp_offset="0;0;-0.03"
                 effort="0.6" />
      </OnButton>
      <OnButton name="unscrew" button="unscrew" mode="step" dwell="1.0">
        <SubTree ID="UnscrewCap" strokes="4" stroke_angle="1.5708" rate="-0.25"
                 return_rate="0.25" stop_button="stop" effort="0.6" />
      </OnButton>
      <OnButton name="bring_closer" button="bring_closer" mode="step" dwell="1.0">
        <SubTree ID="BringCloser" pose="0.7;0;0.25" speed_scale="0.5" />
      </OnButton>
      <OnButton name="pick_place" button="pick_place" mode="step" dwell="1.0">
        <SubTree ID="PickAndPlace" grasp_offset="0;0;-0.025" place_offset="0;0;0.08"
                 effort="0.6" />
      </OnButton>
    </ReactiveFallback>
  </BehaviorTree>

  <BehaviorTree ID="ExtendedKeyboardMode">
    <ReactiveSequence>
      <SpotOnKeyboard />
      <ReactiveFallback>
        <SubTree ID="PaperButtons" />
        <OnButton name="step_down" button="step_down" mode="step" dwell="1.0">
          <TwistJog linear="0;0;-0.025" frame="base" duration="0.4" />
        </OnButton>
        <OnButton name="pitch_plus" button="pitch_plus" mode="hold" dwell="1.0">
          <TwistJog angular="0;0.25;0" frame="tool" />
        </OnButton>
        <OnButton name="pitch_minus" button="pitch_minus" mode="hold" dwell="1.0">
          <TwistJog angular="0;-0.25;0" frame="tool" />
        </OnButton>
      </ReactiveFallback>
    </ReactiveSequence>
  </BehaviorTree>
</root>
