<?xml version="1.0" encoding="UTF-8"?>
<!-- Tick benchmark: 100 nodes of built-in types only (mixed controls, decorators, and
     conditions that flip through Script/ScriptCondition), so BehaviorTree.CPP 4.x can run
     the very same file. Every tick visits most of the tree; it never completes. -->
<root BTCPP_format="4" main_tree_to_execute="TickBench">
  <BehaviorTree ID="TickBench">
   <Sequence name="bench">
    <Script code="phase := 0" />
    <KeepRunningUntilFailure>
      <Sequence name="cycle">
        <Script code="phase := phase >= 3 ? 0 : phase + 1" />
        <ReactiveSequence name="branch0">
          <ScriptCondition code="phase &lt; 4" />
          <Fallback name="choice0">
            <ScriptCondition code="phase == 0" />
            <ScriptCondition code="phase != 0" />
          </Fallback>
          <Sequence name="work0">
            <Script code="counter0 := 0" />
            <ForceSuccess>
              <Fallback>
                <AlwaysFailure />
                <AlwaysSuccess />
              </Fallback>
            </ForceSuccess>
          </Sequence>
        </ReactiveSequence>
        <ReactiveSequence name="branch1">
          <ScriptCondition code="phase &lt; 4" />
          <Fallback name="choice1">
            <ScriptCondition code="phase == 1" />
            <Inverter>
              <ScriptCondition code="phase != 2" />
            </Inverter>
            <ForceSuccess>
              <AlwaysFailure />
            </ForceSuccess>
          </Fallback>
          <Sequence name="work1">
            <Script code="counter1 := 1" />
            <ForceSuccess>
              <Fallback>
                <AlwaysFailure />
                <AlwaysSuccess />
              </Fallback>
            </ForceSuccess>
          </Sequence>
        </ReactiveSequence>
        <ReactiveSequence name="branch2">
          <ScriptCondition code="phase &lt; 4" />
          <Fallback name="choice2">
            <ScriptCondition code="phase == 2" />
            <Inverter>
              <ScriptCondition code="phase != 3" />
            </Inverter>
            <ForceSuccess>
              <AlwaysFailure />
            </ForceSuccess>
          </Fallback>
          <Sequence name="work2">
            <Script code="counter2 := 2" />
            <ForceSuccess>
              <Fallback>
                <AlwaysFailure />
                <AlwaysSuccess />
              </Fallback>
            </ForceSuccess>
          </Sequence>
        </ReactiveSequence>
        <ReactiveSequence name="branch3">
          <ScriptCondition code="phase &lt; 4" />
          <Fallback name="choice3">
            <ScriptCondition code="phase == 3" />
            <Inverter>
              <ScriptCondition code="phase != 0" />
            </Inverter>
            <ForceSuccess>
              <AlwaysFailure />
            </ForceSuccess>
          </Fallback>
          <Sequence name="work3">
            <Script code="counter3 := 3" />
            <ForceSuccess>
              <Fallback>
                <AlwaysFailure />
                <AlwaysSuccess />
              </Fallback>
            </ForceSuccess>
          </Sequence>
        </ReactiveSequence>
        <ReactiveSequence name="branch4">
          <ScriptCondition code="phase &lt; 4" />
          <Fallback name="choice4">
            <ScriptCondition code="phase == 0" />
            <Inverter>
              <ScriptCondition code="phase != 1" />
            </Inverter>
            <ForceSuccess>
              <AlwaysFailure />
            </ForceSuccess>
          </Fallback>
          <Sequence name="work4">
            <Script code="counter4 := 4" />
            <ForceSuccess>
              <Fallback>
                <AlwaysFailure />
                <AlwaysSuccess />
              </Fallback>
            </ForceSuccess>
          </Sequence>
        </ReactiveSequence>
        <ReactiveSequence name="branch5">
          <ScriptCondition code="phase &lt; 4" />
          <Fallback name="choice5">
            <ScriptCondition code="phase == 1" />
            <Inverter>
              <ScriptCondition code="phase != 2" />
            </Inverter>
            <ForceSuccess>
              <AlwaysFailure />
            </ForceSuccess>
          </Fallback>
          <Sequence name="work5">
            <Script code="counter5 := 5" />
            <ForceSuccess>
              <Fallback>
                <AlwaysFailure />
                <AlwaysSuccess />
              </Fallback>
            </ForceSuccess>
          </Sequence>
        </ReactiveSequence>
        <ReactiveSequence name="branch6">
          <ScriptCondition code="phase &lt; 4" />
          <Fallback name="choice6">
            <ScriptCondition code="phase == 2" />
            <Inverter>
              <ScriptCondition code="phase != 3" />
            </Inverter>
            <ForceSuccess>
              <AlwaysFailure />
            </ForceSuccess>
          </Fallback>
          <Sequence name="work6">
            <Script code="counter6 := 6" />
            <ForceSuccess>
              <Fallback>
                <AlwaysFailure />
                <AlwaysSuccess />
              </Fallback>
            </ForceSuccess>
          </Sequence>
        </ReactiveSequence>
      </Sequence>
    </KeepRunningUntilFailure>
   </Sequence>
  </BehaviorTree>
</root>
