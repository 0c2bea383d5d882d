<?xml version="1.0"?>
<!-- A task that cannot succeed: the idle tree never brings the tool to the bread. -->
<scenario name="fails" tree="idle_tree.xml" seed="3" timeout="20">
  <point object="bread" for="0.5"/>
  <expect_near object="bread" tolerance="0.02" within="1.0"/>
</scenario>
