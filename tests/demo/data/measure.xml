<?xml version="1.0"?>
<!-- Two measured "targets" the arm is always near (generous tolerances): exercises the demo's
     reaching figures without a task that moves the arm. -->
<scenario name="measure" tree="idle_tree.xml" seed="3" timeout="20">
  <mark name="start"/>
  <point object="bread" for="0.5"/>
  <expect_near point="0.3 0 0.3" tolerance="2.0" since="start" measure="near"/>
  <wait for="0.5"/>
  <expect_near point="0.3 0 0.3" tolerance="2.0" since="start" measure="far"/>
</scenario>
