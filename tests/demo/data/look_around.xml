<?xml version="1.0"?>
<!-- A short demo task: the user rests the laser on the bread, then on the bottle, then looks
     away; the idle tree never moves the arm. -->
<scenario name="look_around" tree="idle_tree.xml" seed="3" timeout="20">
  <point object="bread" for="1.0"/>
  <point object="bottle" for="1.0"/>
  <look_away for="0.5"/>
  <expect_still for="0.5"/>
</scenario>
