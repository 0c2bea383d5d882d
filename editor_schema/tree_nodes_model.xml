<?xml version="1.0" encoding="UTF-8"?>
<root BTCPP_format="4">
    <TreeNodesModel>
        <Action ID="AlwaysFailure">
            <MetaFields>
                <Metadata description="Returns FAILURE"/>
            </MetaFields>
        </Action>
        <Action ID="AlwaysSuccess">
            <MetaFields>
                <Metadata description="Returns SUCCESS"/>
            </MetaFields>
        </Action>
        <Decorator ID="Delay">
            <MetaFields>
                <Metadata description="Waits delay_msec, then ticks the child"/>
            </MetaFields>
            <input_port name="delay_msec" type="int">wait this long before ticking the child [ms]</input_port>
        </Decorator>
        <Control ID="Fallback">
            <MetaFields>
                <Metadata description="Ticks children in order until one succeeds; fails when all fail"/>
            </MetaFields>
        </Control>
        <Decorator ID="ForceFailure">
            <MetaFields>
                <Metadata description="Completes with FAILURE whatever the child returns"/>
            </MetaFields>
        </Decorator>
        <Decorator ID="ForceSuccess">
            <MetaFields>
                <Metadata description="Completes with SUCCESS whatever the child returns"/>
            </MetaFields>
        </Decorator>
        <Action ID="GoToPose">
            <MetaFields>
                <Metadata description="Plans and executes a collision-free motion to the named joint configuration `pose` (home, ...). An unknown name is an error listing the known ones."/>
            </MetaFields>
            <input_port name="pose" type="string" default="home">a named joint configuration of the robot config (home, ...)</input_port>
            <input_port name="speed_scale" type="double" default="1">fraction of the nominal joint speeds, (0, 1], times the context's speed scale</input_port>
        </Action>
        <Action ID="Grip">
            <MetaFields>
                <Metadata description="Opens or closes the gripper. SUCCESS when open, or closed (on an object or fully); FAILURE on a gripper fault, after timeout, or without a gripper. Output holding."/>
            </MetaFields>
            <input_port name="action" type="string" default="close">open | close</input_port>
            <input_port name="effort" type="double" default="0.5">closing effort, fraction 0..1 of the gripper's maximum</input_port>
            <input_port name="timeout" type="double" default="3">[s] FAILURE when the jaws have not finished by then</input_port>
            <output_port name="holding" type="bool">true when the jaws hold an object at the end</output_port>
        </Action>
        <Condition ID="GripperClosed">
            <MetaFields>
                <Metadata description="SUCCESS when the gripper is closed to at most max_opening of its maximum, or holds something; FAILURE without a gripper"/>
            </MetaFields>
            <input_port name="max_opening" type="double" default="0.1">SUCCESS when the opening is at most this fraction of the maximum</input_port>
        </Condition>
        <Condition ID="GripperHolding">
            <MetaFields>
                <Metadata description="SUCCESS when the gripper holds something between its jaws; FAILURE without a gripper"/>
            </MetaFields>
        </Condition>
        <Condition ID="GripperOpen">
            <MetaFields>
                <Metadata description="SUCCESS when the gripper is open at least min_opening of its maximum and holds nothing; FAILURE without a gripper"/>
            </MetaFields>
            <input_port name="min_opening" type="double" default="0.9">SUCCESS when the opening is at least this fraction of the maximum</input_port>
        </Condition>
        <Control ID="IfThenElse">
            <MetaFields>
                <Metadata description="if child 1 succeeds run child 2, else child 3"/>
            </MetaFields>
        </Control>
        <Decorator ID="Inverter">
            <MetaFields>
                <Metadata description="SUCCESS becomes FAILURE and FAILURE becomes SUCCESS"/>
            </MetaFields>
        </Decorator>
        <Decorator ID="KeepRunningUntilFailure">
            <MetaFields>
                <Metadata description="Runs the child again until it fails"/>
            </MetaFields>
        </Decorator>
        <Decorator ID="OnButton">
            <MetaFields>
                <Metadata description="Runs its child when the laser spot presses `button` (rests on it for `dwell`); FAILURE while waiting for a press. mode=hold: ticks the child while the spot stays on the button and returns its status; the spot seen elsewhere halts the child at once (FAILURE), no spot at all is tolerated for max_dropout. mode=toggle: a press starts the child, which runs (RUNNING) wherever the spot is until a second press after the spot left the button (child halted, SUCCESS) or until it ends (its status). mode=step: a press runs the child once to completion (RUNNING meanwhile, then its status). After the child ends, a new press needs the spot to leave the button first"/>
            </MetaFields>
            <input_port name="button" type="string">name of the button in the keyboard layout</input_port>
            <input_port name="mode" type="string" default="hold">hold: the child runs while the spot stays on the button; toggle: a press starts it, a second press stops it; step: a press runs it once</input_port>
            <input_port name="dwell" type="double" default="1">how long the spot must rest [s]</input_port>
            <input_port name="max_dropout" type="double" default="0.2">longest run without any spot that does not end a dwell or a hold [s]</input_port>
            <input_port name="max_age" type="double" default="0.2">an observation older than this is no spot [s]</input_port>
        </Decorator>
        <Control ID="Parallel">
            <MetaFields>
                <Metadata description="Ticks all children; succeeds or fails by counts"/>
            </MetaFields>
            <input_port name="success_count" type="int" default="-1">children that must succeed; negative counts from the number of children (-1: all)</input_port>
            <input_port name="failure_count" type="int" default="1">children that must fail for the node to fail; negative counts from the number of children</input_port>
        </Control>
        <Action ID="PlanAndGo">
            <MetaFields>
                <Metadata description="Plans a collision-free motion of the tool to target + offset (top grasp or the current orientation) and executes it. RUNNING while moving, SUCCESS at the end; FAILURE with a reported reason when the target is unreachable or no path exists, or on an arm fault. Halting stops the arm on the planned path."/>
            </MetaFields>
            <input_port name="target" type="Vector3">point to move the tool to [m, base_link]</input_port>
            <input_port name="orientation" type="string" default="top">top: tool z pointing down, yaw free (top grasp); current: keep the tool's current orientation</input_port>
            <input_port name="offset" type="Vector3" default="0;0;0">added to target [m, base_link], e.g. 0;0;0.1 to stop 10 cm above it</input_port>
            <input_port name="speed_scale" type="double" default="1">fraction of the nominal joint speeds, (0, 1], times the context's speed scale</input_port>
            <output_port name="error" type="string">why the motion failed; empty on success</output_port>
        </Action>
        <Decorator ID="Precondition">
            <MetaFields>
                <Metadata description="Runs the child only when the `if` script holds"/>
            </MetaFields>
            <input_port name="if" type="string">condition script; the child runs only while it holds</input_port>
            <input_port name="else" type="string" default="FAILURE">status returned when the condition is false</input_port>
        </Decorator>
        <Control ID="ReactiveFallback">
            <MetaFields>
                <Metadata description="Fallback that re-checks every child from the first on each tick"/>
            </MetaFields>
        </Control>
        <Control ID="ReactiveSequence">
            <MetaFields>
                <Metadata description="Re-checks every child from the first on each tick; halts later ones"/>
            </MetaFields>
        </Control>
        <Decorator ID="Repeat">
            <MetaFields>
                <Metadata description="Runs the child num_cycles times while it succeeds"/>
            </MetaFields>
            <input_port name="num_cycles" type="int">times to run the child; -1 for ever</input_port>
        </Decorator>
        <Decorator ID="RetryUntilSuccessful">
            <MetaFields>
                <Metadata description="Retries a failing child up to num_attempts times"/>
            </MetaFields>
            <input_port name="num_attempts" type="int">attempts before giving up; -1 for ever</input_port>
        </Decorator>
        <Decorator ID="RunOnce">
            <MetaFields>
                <Metadata description="Runs the child only once"/>
            </MetaFields>
            <input_port name="then_skip" type="bool" default="true">after the first run: true returns SKIPPED, false repeats the first result</input_port>
        </Decorator>
        <Action ID="Script">
            <MetaFields>
                <Metadata description="Runs a script; SUCCESS unless it cannot be evaluated"/>
            </MetaFields>
            <input_port name="code" type="string">statements to run, e.g. count += 1</input_port>
        </Action>
        <Condition ID="ScriptCondition">
            <MetaFields>
                <Metadata description="SUCCESS when the script&apos;s value holds"/>
            </MetaFields>
            <input_port name="code" type="string">expression; SUCCESS when it holds, e.g. count &gt;= 3</input_port>
        </Condition>
        <Control ID="Sequence">
            <MetaFields>
                <Metadata description="Ticks children in order; fails as soon as one fails, succeeds when all succeed"/>
            </MetaFields>
        </Control>
        <Control ID="SequenceWithMemory">
            <MetaFields>
                <Metadata description="Like Sequence, but after a failure resumes from the failed child"/>
            </MetaFields>
        </Control>
        <Action ID="SetBlackboard">
            <MetaFields>
                <Metadata description="Writes value into the entry output_key"/>
            </MetaFields>
            <input_port name="value" type="any">value to write: a literal, or {key} to copy another entry</input_port>
            <input_port name="output_key" type="string">the blackboard key to write (with or without braces)</input_port>
        </Action>
        <Action ID="SetSpeedScale">
            <MetaFields>
                <Metadata description="Sets the fraction of the nominal speeds that later motions and jogs use; SUCCESS"/>
            </MetaFields>
            <input_port name="scale" type="double" default="1">fraction of the nominal speeds for motions and jogs, (0, 1]</input_port>
        </Action>
        <Action ID="Sleep">
            <MetaFields>
                <Metadata description="RUNNING for msec, then SUCCESS"/>
            </MetaFields>
            <input_port name="msec" type="int">how long to wait [ms]</input_port>
        </Action>
        <Condition ID="SpotInButton">
            <MetaFields>
                <Metadata description="SUCCESS once the spot has rested on `button` for `dwell` and is still on it (dropouts up to max_dropout tolerated); the spot seen elsewhere ends the press"/>
            </MetaFields>
            <input_port name="button" type="string">name of the button in the keyboard layout</input_port>
            <input_port name="dwell" type="double" default="1">how long the spot must rest [s]</input_port>
            <input_port name="max_dropout" type="double" default="0.5">longest run without the spot that does not end the dwell [s]</input_port>
            <input_port name="max_age" type="double" default="0.2">an observation older than this is no spot [s]</input_port>
        </Condition>
        <Condition ID="SpotInRegion">
            <MetaFields>
                <Metadata description="SUCCESS while a fresh spot lies inside the box min..max (base_link; default: the workspace)"/>
            </MetaFields>
            <input_port name="min" type="Vector3" default="0.15;-0.35;-0.02">lower corner of the box [m, base_link]</input_port>
            <input_port name="max" type="Vector3" default="0.75;0.35;0.4">upper corner of the box [m, base_link]</input_port>
            <input_port name="max_age" type="double" default="0.2">an observation older than this is no spot [s]</input_port>
        </Condition>
        <Condition ID="SpotOnKeyboard">
            <MetaFields>
                <Metadata description="SUCCESS while a fresh spot lies on the keyboard (on a button grown by `margin`, within the layout&apos;s plane tolerance); writes the button under it (or &quot;&quot;) to `button`"/>
            </MetaFields>
            <input_port name="max_age" type="double" default="0.2">an observation older than this is no spot [s]</input_port>
            <input_port name="margin" type="double" default="0">counts points this far around the buttons [m]</input_port>
            <output_port name="button" type="string">the button under the spot, or ""</output_port>
        </Condition>
        <Condition ID="SpotSeen">
            <MetaFields>
                <Metadata description="SUCCESS while the camera sees a fresh laser spot (acquired within max_age); writes its position to `point`"/>
            </MetaFields>
            <input_port name="max_age" type="double" default="0.2">an observation older than this is no spot [s]</input_port>
            <output_port name="point" type="Vector3">where the spot is [m, base_link]</output_port>
        </Condition>
        <Condition ID="SpotStable">
            <MetaFields>
                <Metadata description="SUCCESS once the spot has rested within `radius` of its mean for `duration` (and while it still does), tolerating dropouts up to max_dropout; writes the dwell&apos;s mean to `point`. Stateful: a node not ticked for longer than max_dropout starts a new dwell"/>
            </MetaFields>
            <input_port name="radius" type="double" default="0.04">the spot must stay within this of the dwell's mean [m]</input_port>
            <input_port name="duration" type="double" default="3">how long the spot must rest [s]</input_port>
            <input_port name="max_dropout" type="double" default="0.5">longest run without the spot that does not end the dwell [s]</input_port>
            <input_port name="max_age" type="double" default="0.2">an observation older than this is no spot [s]</input_port>
            <output_port name="point" type="Vector3">the dwell point: mean of the dwell [m, base_link]</output_port>
        </Condition>
        <Action ID="StopArm">
            <MetaFields>
                <Metadata description="Drops any jog command and stops the arm. SUCCESS."/>
            </MetaFields>
        </Action>
        <Control ID="Switch2">
            <MetaFields>
                <Metadata description="Runs the child whose case matches `variable`"/>
            </MetaFields>
            <input_port name="variable" type="string">value to compare with each case</input_port>
            <input_port name="case_1" type="string">value that selects child 1</input_port>
            <input_port name="case_2" type="string">value that selects child 2</input_port>
        </Control>
        <Control ID="Switch3">
            <MetaFields>
                <Metadata description="Runs the child whose case matches `variable`"/>
            </MetaFields>
            <input_port name="variable" type="string">value to compare with each case</input_port>
            <input_port name="case_1" type="string">value that selects child 1</input_port>
            <input_port name="case_2" type="string">value that selects child 2</input_port>
            <input_port name="case_3" type="string">value that selects child 3</input_port>
        </Control>
        <Control ID="Switch4">
            <MetaFields>
                <Metadata description="Runs the child whose case matches `variable`"/>
            </MetaFields>
            <input_port name="variable" type="string">value to compare with each case</input_port>
            <input_port name="case_1" type="string">value that selects child 1</input_port>
            <input_port name="case_2" type="string">value that selects child 2</input_port>
            <input_port name="case_3" type="string">value that selects child 3</input_port>
            <input_port name="case_4" type="string">value that selects child 4</input_port>
        </Control>
        <Control ID="Switch5">
            <MetaFields>
                <Metadata description="Runs the child whose case matches `variable`"/>
            </MetaFields>
            <input_port name="variable" type="string">value to compare with each case</input_port>
            <input_port name="case_1" type="string">value that selects child 1</input_port>
            <input_port name="case_2" type="string">value that selects child 2</input_port>
            <input_port name="case_3" type="string">value that selects child 3</input_port>
            <input_port name="case_4" type="string">value that selects child 4</input_port>
            <input_port name="case_5" type="string">value that selects child 5</input_port>
        </Control>
        <Control ID="Switch6">
            <MetaFields>
                <Metadata description="Runs the child whose case matches `variable`"/>
            </MetaFields>
            <input_port name="variable" type="string">value to compare with each case</input_port>
            <input_port name="case_1" type="string">value that selects child 1</input_port>
            <input_port name="case_2" type="string">value that selects child 2</input_port>
            <input_port name="case_3" type="string">value that selects child 3</input_port>
            <input_port name="case_4" type="string">value that selects child 4</input_port>
            <input_port name="case_5" type="string">value that selects child 5</input_port>
            <input_port name="case_6" type="string">value that selects child 6</input_port>
        </Control>
        <Condition ID="TargetReachable">
            <MetaFields>
                <Metadata description="SUCCESS when inverse kinematics finds a collision-free configuration within the joint limits that puts the tool at target + offset (top grasp or the current orientation)."/>
            </MetaFields>
            <input_port name="target" type="Vector3">point to move the tool to [m, base_link]</input_port>
            <input_port name="orientation" type="string" default="top">top: tool z pointing down, yaw free (top grasp); current: keep the tool's current orientation</input_port>
            <input_port name="offset" type="Vector3" default="0;0;0">added to target [m, base_link], e.g. 0;0;0.1 to stop 10 cm above it</input_port>
        </Condition>
        <Decorator ID="Timeout">
            <MetaFields>
                <Metadata description="Halts the child and fails when it runs longer than msec"/>
            </MetaFields>
            <input_port name="msec" type="int">the child fails when it runs longer than this [ms]</input_port>
        </Decorator>
        <Action ID="TwistJog">
            <MetaFields>
                <Metadata description="Jogs the tool with a constant twist, refreshed every tick (the control loop stops the arm when ticks stop). RUNNING until halted, or SUCCESS after duration. Halting stops."/>
            </MetaFields>
            <input_port name="linear" type="Vector3" default="0;0;0">tool origin velocity [m/s] in `frame` (the paper jogs at 0.025 m/s)</input_port>
            <input_port name="angular" type="Vector3" default="0;0;0">angular velocity [rad/s] about the tool origin, about the axes of `frame` (the paper: 0.25 rad/s)</input_port>
            <input_port name="frame" type="string" default="base">base: base_link axes; tool: the tool frame's axes</input_port>
            <input_port name="duration" type="double" default="0">[s] SUCCESS after this long; 0: jog until halted</input_port>
        </Action>
        <Action ID="UserFeedback">
            <MetaFields>
                <Metadata description="Beeps (`beep`) and/or speaks (`say`) to the user; SUCCESS, also without a feedback device"/>
            </MetaFields>
            <input_port name="beep" type="string" default="confirm">info, confirm, warning, error or none</input_port>
            <input_port name="say" type="string" default="">a short phrase to speak; "" says nothing</input_port>
        </Action>
        <Control ID="WhileDoElse">
            <MetaFields>
                <Metadata description="Reactive IfThenElse: the condition is re-checked on every tick"/>
            </MetaFields>
        </Control>
        <Action ID="Yaw">
            <MetaFields>
                <Metadata description="Rotates the gripper about its own pointing axis (tool z) at rate. angle 0: until halted; else SUCCESS after turning |angle| (unscrewing n turns: n*6.283). Halting stops."/>
            </MetaFields>
            <input_port name="rate" type="double" default="0.25">[rad/s] about the tool z axis (the gripper's pointing axis); the sign gives the direction</input_port>
            <input_port name="angle" type="double" default="0">[rad] SUCCESS after rotating |angle| (measured on the tool pose); 0: rotate until halted. n turns: n*6.283</input_port>
        </Action>
    </TreeNodesModel>
</root>
