<?xml version="1.0" encoding="UTF-8"?>
<!-- Assisted routine "unscrew cap" (the paper's bottle task): with the jaws around a cap, turn it
     in yaw by a set number of strokes. A wrist cannot spin for ever (joint limits), so each
     stroke grips, turns `stroke_angle`, lets go and turns back: n strokes turn the cap by
     n * stroke_angle (4 strokes of 1.5708 rad = one full turn). Looking at the stop button for
     1 s stops it at once, wherever it is. Ends holding the cap.
     Inputs (SubTree attributes):
       strokes       number of strokes (integer)
       stroke_angle  cap rotation per stroke [rad]
       rate          yaw rate while turning the cap [rad/s]; the sign is the direction about the
                     tool z axis (tool z points down: negative = anticlockwise seen from above =
                     unscrewing a right-hand thread)
       return_rate   yaw rate of the turn back with the jaws open [rad/s], opposite sign to rate
       stop_button   button that stops the routine
       effort        grip effort, 0..1 -->
<root BTCPP_format="4" main_tree_to_execute="UnscrewCap">
  <BehaviorTree ID="UnscrewCap">
    <ReactiveSequence>
      <Inverter>
        <SpotInButton name="stop_pressed" button="{stop_button}" dwell="1.0" />
      </Inverter>
      <Sequence>
        <Repeat num_cycles="{strokes}">
          <Sequence>
            <Grip name="grip_cap" action="close" effort="{effort}" />
            <GripperHolding />
            <Yaw name="turn_cap" rate="{rate}" angle="{stroke_angle}" />
            <Grip name="release_cap" action="open" />
            <Yaw name="turn_back" rate="{return_rate}" angle="{stroke_angle}" />
          </Sequence>
        </Repeat>
        <Grip name="hold_cap" action="close" effort="{effort}" />
      </Sequence>
    </ReactiveSequence>
  </BehaviorTree>
</root>
