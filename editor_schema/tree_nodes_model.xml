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
        <Control ID="Parallel">
            <MetaFields>
                <Metadata description="Ticks all children; succeeds or fails by counts"/>
            </MetaFields>
            <input_port name="success_count" type="int" default="-1">children that must succeed; negative counts from the number of children (-1: all)</input_port>
            <input_port name="failure_count" type="int" default="1">children that must fail for the node to fail; negative counts from the number of children</input_port>
        </Control>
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
        <Action ID="Sleep">
            <MetaFields>
                <Metadata description="RUNNING for msec, then SUCCESS"/>
            </MetaFields>
            <input_port name="msec" type="int">how long to wait [ms]</input_port>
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
        <Decorator ID="Timeout">
            <MetaFields>
                <Metadata description="Halts the child and fails when it runs longer than msec"/>
            </MetaFields>
            <input_port name="msec" type="int">the child fails when it runs longer than this [ms]</input_port>
        </Decorator>
        <Control ID="WhileDoElse">
            <MetaFields>
                <Metadata description="Reactive IfThenElse: the condition is re-checked on every tick"/>
            </MetaFields>
        </Control>
    </TreeNodesModel>
</root>
