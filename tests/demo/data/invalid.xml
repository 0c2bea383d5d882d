<?xml version="1.0"?>
<scenario name="invalid" tree="idle_tree.xml">
  <point object="no_such_object" for="0.5"/>
</scenario>
